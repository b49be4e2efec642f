// SPDX-License-Identifier: Apache-2.0
// Run by ctest with OPENCV_OPENCL_DEVICE=:CPU:, so that OpenCV itself uses the CPU device: the
// matcher must then work in OpenCV's context and queue, and honour cv::ocl::setUseOpenCL(false).
#include "ocl/program.hpp"
#include "opencv_dt/opencv_dt.hpp"
#include "video_checks.hpp"

#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <gtest/gtest.h>
#include <opencv2/core/ocl.hpp>

#include <chrono>
#include <future>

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
    ASSERT_TRUE(cv::ocl::useOpenCL())
        << "this test needs OPENCV_OPENCL_DEVICE=:CPU: (set by ctest)";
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
    EXPECT_EQ(m->getDeviceInfo(),
              "C++ reference (OpenCL disabled by cv::ocl::setUseOpenCL(false))");
    EXPECT_FALSE(cv::ocl::useOpenCL());  // the caller's state is untouched
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    EXPECT_THROW(m->compute(l, r, d), cv::Exception);
    cv::ocl::setUseOpenCL(true);
    m->compute(l, r, d);
    EXPECT_EQ(m->getDeviceInfo().rfind("OpenCL (OpenCV context)", 0), 0u);
}

// ---- video: UMat in and out in OpenCV's context ----

namespace {

struct Frame
{
    Mat left, right;
};

std::vector<Frame> frames(int n, Size size)
{
    std::vector<Frame> f(n);
    for (int i = 0; i < n; ++i)
    {
        Mat big = texture(Size(size.width + 12, size.height), 100 + i);
        f[i].left = big(Rect(0, 0, size.width, size.height)).clone();
        f[i].right = big(Rect(3 + i, 0, size.width, size.height)).clone();
    }
    return f;
}

Ptr<StereoDTMatcher> videoMatcher()
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(16);
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    m->setConfidenceEnabled(true);
    return m;
}

}  // namespace

// After the first frame: no device buffer allocated (OpenCV's allocator counts every UMat it
// hands out), the same device memory, no program built.
TEST(OpenCVContextVideo, NoAllocationNorBuildAfterTheFirstFrame)
{
    ASSERT_TRUE(cv::ocl::useOpenCL());
    const std::vector<Frame> f = frames(4, Size(150, 70));
    std::vector<UMat> l(f.size()), r(f.size());
    for (size_t i = 0; i < f.size(); ++i)
    {
        f[i].left.copyTo(l[i]);
        f[i].right.copyTo(r[i]);
    }
    Ptr<StereoDTMatcher> m = videoMatcher();
    UMat d, conf, right;
    m->compute(l[0], r[0], d);
    m->getConfidenceMap(conf);
    m->getRightDisparity(right);
    const size_t memory = m->getDeviceMemoryUsage();
    const uint64_t device = dttest::deviceAllocations();
    const int programs = dt::ocl::programsBuilt();
    dttest::CountingAllocator host;
    for (size_t i = 1; i < f.size(); ++i)
    {
        m->compute(l[i], r[i], d);
        m->getConfidenceMap(conf);
        m->getRightDisparity(right);
        EXPECT_EQ(m->getDeviceMemoryUsage(), memory) << "frame " << i;
    }
    EXPECT_EQ(dttest::deviceAllocations(), device);
    EXPECT_EQ(dt::ocl::programsBuilt(), programs);
    EXPECT_EQ(host.count, 0);
    cv::ocl::finish();
}

// compute() with UMats only enqueues: with OpenCV's queue held by a user event that is not yet
// complete, it still returns (a finish() or a blocking read inside would wait for the event
// forever); once the event completes, the output equals the synchronous Mat result.
TEST(OpenCVContextVideo, ComputeReturnsWithoutWaitingForTheDevice)
{
    const std::vector<Frame> f = frames(1, Size(150, 70));
    Ptr<StereoDTMatcher> m = videoMatcher();
    Mat expected;
    m->compute(f[0].left, f[0].right, expected);  // also builds every program
    UMat l, r, d;
    f[0].left.copyTo(l);
    f[0].right.copyTo(r);
    cv::ocl::finish();
    cl_context ctx = (cl_context)cv::ocl::Context::getDefault().ptr();
    cl_command_queue queue = (cl_command_queue)cv::ocl::Queue::getDefault().ptr();
    cl_int err = CL_SUCCESS;
    cl_event gate = clCreateUserEvent(ctx, &err);
    ASSERT_EQ(err, CL_SUCCESS);
    ASSERT_EQ(clEnqueueBarrierWithWaitList(queue, 1, &gate, nullptr), CL_SUCCESS);
    std::future<void> call = std::async(std::launch::async, [&] { m->compute(l, r, d); });
    const bool returned = call.wait_for(std::chrono::seconds(60)) == std::future_status::ready;
    ASSERT_EQ(clSetUserEventStatus(gate, CL_COMPLETE), CL_SUCCESS);  // lets the queue run
    call.get();
    clReleaseEvent(gate);
    EXPECT_TRUE(returned) << "compute() waited for the device";
    EXPECT_EQ(cv::norm(d.getMat(ACCESS_READ), expected, NORM_INF), 0);
}

// Frames enqueued one after the other, each into its own output, read only at the end: each
// equals its synchronous result (Mat in and out, which waits); so do the confidence maps and
// right views read right after each compute() into UMats.
TEST(OpenCVContextVideo, PipelinedResultsReadLaterAreRight)
{
    const std::vector<Frame> f = frames(4, Size(150, 70));
    Ptr<StereoDTMatcher> m = videoMatcher();
    std::vector<Mat> disp(f.size()), conf(f.size()), right(f.size());
    for (size_t i = 0; i < f.size(); ++i)
    {
        m->compute(f[i].left, f[i].right, disp[i]);
        m->getConfidenceMap(conf[i]);
        m->getRightDisparity(right[i]);
    }
    std::vector<UMat> l(f.size()), r(f.size()), ud(f.size()), uc(f.size()), ur(f.size());
    for (size_t i = 0; i < f.size(); ++i)
    {
        f[i].left.copyTo(l[i]);
        f[i].right.copyTo(r[i]);
    }
    for (size_t i = 0; i < f.size(); ++i)
    {
        m->compute(l[i], r[i], ud[i]);
        m->getConfidenceMap(uc[i]);
        m->getRightDisparity(ur[i]);
    }
    for (size_t i = 0; i < f.size(); ++i)
    {
        EXPECT_EQ(cv::norm(ud[i].getMat(ACCESS_READ), disp[i], NORM_INF), 0) << "frame " << i;
        EXPECT_EQ(cv::norm(uc[i].getMat(ACCESS_READ), conf[i], NORM_INF), 0) << "frame " << i;
        EXPECT_EQ(cv::norm(ur[i].getMat(ACCESS_READ), right[i], NORM_INF), 0) << "frame " << i;
    }
}
