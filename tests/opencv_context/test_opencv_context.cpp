// Run by ctest with OPENCV_OPENCL_DEVICE=:CPU:, so that OpenCV itself uses the CPU device: the
// matcher must then work in OpenCV's context and queue, and honour cv::ocl::setUseOpenCL(false).
#include "opencv_dt/opencv_dt.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/ocl.hpp>

using namespace cv;
using namespace cv::dt;

namespace {

Mat texture(Size size, uint64_t seed)
{
    Mat m(size, CV_8UC3);
    RNG(seed).fill(m, RNG::UNIFORM, 0, 256);
    return m;
}

}  // namespace

TEST(OpenCVContext, UsesOpenCVsContextAndKeepsUMatsOnTheDevice)
{
    ASSERT_TRUE(cv::ocl::useOpenCL()) << "this test needs OPENCV_OPENCL_DEVICE=:CPU: (set by ctest)";
    Mat big = texture(Size(140, 60), 5);
    Mat l = big(Rect(0, 0, 120, 60)).clone(), r = big(Rect(6, 0, 120, 60)).clone();
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(16);
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    UMat ul = l.getUMat(ACCESS_READ), ur = r.getUMat(ACCESS_READ), ud;
    m->compute(ul, ur, ud);
    EXPECT_EQ(m->getDeviceInfo().rfind("OpenCL (OpenCV context)", 0), 0u) << m->getDeviceInfo();
    ASSERT_EQ(ud.type(), CV_16S);
    EXPECT_NE(ud.handle(ACCESS_READ), nullptr);  // a device buffer of OpenCV's context

    // The same values through Mat and through the C++ reference.
    Mat d, dRef;
    m->compute(l, r, d);
    EXPECT_EQ(cv::norm(ud.getMat(ACCESS_READ), d, NORM_INF), 0);
    m->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    m->compute(l, r, dRef);
    EXPECT_GE(countNonZero(d == dRef), int(0.995 * d.total()));
    // true disparity 6 in the interior (within a quarter pixel)
    Mat inner;
    d(Rect(20, 0, 100, 60)).convertTo(inner, CV_32F, 1.0 / 16);
    EXPECT_GE(countNonZero(abs(inner - 6.0f) <= 0.25f), int(0.98 * 100 * 60));
}

TEST(OpenCVContext, SetUseOpenCLFalseSelectsTheReferencePath)
{
    Mat big = texture(Size(100, 40), 9);
    Mat l = big(Rect(0, 0, 90, 40)).clone(), r = big(Rect(4, 0, 90, 40)).clone(), d;
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(8);
    cv::ocl::setUseOpenCL(false);
    m->compute(l, r, d);
    EXPECT_EQ(m->getDeviceInfo(), "C++ reference (OpenCL disabled by cv::ocl::setUseOpenCL(false))");
    EXPECT_FALSE(cv::ocl::useOpenCL());  // the caller's state is untouched
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    EXPECT_THROW(m->compute(l, r, d), cv::Exception);
    cv::ocl::setUseOpenCL(true);
    m->compute(l, r, d);
    EXPECT_EQ(m->getDeviceInfo().rfind("OpenCL (OpenCV context)", 0), 0u);
}
