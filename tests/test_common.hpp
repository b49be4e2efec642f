// SPDX-License-Identifier: Apache-2.0
// Helpers shared by the tests: an OpenCL context for stage tests, random and real inputs.
#ifndef OPENCV_DT_TEST_COMMON_HPP
#define OPENCV_DT_TEST_COMMON_HPP

#include "ocl/device.hpp"
#include "opencv_dt/opencv_dt.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>

#include <memory>
#include <string>

namespace dttest {

/** Stage tests run their UMat overloads on the device the matcher would use. No device: the
test fails in SetUp (selectTarget(EXEC_OPENCL) throws), it never skips. */
class OclStageTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        target_ = cv::dt::ocl::selectTarget(cv::dt::StereoDTMatcher::EXEC_OPENCL);
        ASSERT_NE(target_.kind, cv::dt::ocl::Target::REFERENCE);
        scope_.reset(new cv::dt::ocl::TargetScope(target_));
        ASSERT_TRUE(cv::ocl::useOpenCL());
    }
    void TearDown() override { scope_.reset(); }

    cv::dt::ocl::Target target_;
    std::unique_ptr<cv::dt::ocl::TargetScope> scope_;
};

/** Runs `f`, expects a cv::Exception whose message contains `what`. */
template <class F> void expectError(F f, const std::string& what)
{
    try
    {
        f();
        ADD_FAILURE() << "no exception; expected one saying '" << what << "'";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find(what), std::string::npos) << "message: " << e.msg;
    }
}

inline std::string dataPath(const std::string& rel)
{
    return std::string(OPENCV_DT_DATA_DIR) + "/" + rel;
}

/** A smooth random image with texture and edges, so that matching is meaningful. */
inline cv::Mat randomImage(cv::Size size, int type, uint64_t seed)
{
    cv::RNG rng(seed);
    cv::Mat m(size, type);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
}

/** Pair with a known constant disparity: right(x) = left(x + d). */
inline void shiftedPair(cv::Size size, int type, int d, uint64_t seed, cv::Mat& left,
                        cv::Mat& right)
{
    cv::Mat big = randomImage(cv::Size(size.width + d, size.height), type, seed);
    left = big(cv::Rect(0, 0, size.width, size.height)).clone();
    right = big(cv::Rect(d, 0, size.width, size.height)).clone();
}

inline double maxAbsDiff(const cv::Mat& a, const cv::Mat& b)
{
    return cv::norm(a, b, cv::NORM_INF);
}

/** Largest |a-b| / max(|a|, |b|, floor). */
inline double maxRelDiff(const cv::Mat& a, const cv::Mat& b, double floor = 1e-6)
{
    CV_Assert(a.type() == CV_32F && b.type() == CV_32F && a.size() == b.size());
    double m = 0;
    for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x)
        {
            double u = a.at<float>(y, x), v = b.at<float>(y, x);
            m = std::max(m, std::abs(u - v) / std::max({ std::abs(u), std::abs(v), floor }));
        }
    return m;
}

}  // namespace dttest

#endif
