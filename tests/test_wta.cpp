// SPDX-License-Identifier: Apache-2.0
// Stage 4 (winner-takes-all): OpenCL against the C++ reference, and its rules.
#include "stage_cases.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

#include <algorithm>
#include <limits>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

class WtaStage : public dttest::OclStageTest, public ::testing::WithParamInterface<StageCase>
{};

TEST_P(WtaStage, OpenCLMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    const int D = c.numDisparities;
    Mat vol(c.size.height, c.size.width * D, CV_32F);
    RNG(31).fill(vol, RNG::UNIFORM, 0.0f, 1.0f);
    stages::DisparityRange range{ c.minDisparity, D };
    for (bool subpixel : { false, true })
    {
        Mat d;
        stages::wta(vol, c.size, range, subpixel, d);
        UMat ud;
        stages::wta(vol.getUMat(ACCESS_READ), c.size, range, subpixel, ud);
        EXPECT_EQ(dttest::maxAbsDiff(d, ud.getMat(ACCESS_READ)), 0)
            << c << " subpixel " << subpixel;
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, WtaStage, ::testing::ValuesIn(dttest::stageCases()));

TEST(WtaReference, ValidRangeTiesAndParabola)
{
    const Size size(6, 1);
    const int D = 4;
    stages::DisparityRange range{ 0, D };
    Mat vol(1, size.width * D, CV_32F, Scalar(1.0f));
    // x = 5: costs (k=0..3) 0.5, 0.2, 0.3, 0.9: minimum at 1, parabola offset
    float* c = vol.ptr<float>(0) + 5 * D;
    c[0] = 0.5f;
    c[1] = 0.2f;
    c[2] = 0.3f;
    c[3] = 0.9f;
    // x = 1: only d = 0, 1 are inside; d = 3 would be cheaper but its match is outside.
    c = vol.ptr<float>(0) + 1 * D;
    c[0] = 0.4f;
    c[1] = 0.4f;
    c[2] = 0.8f;
    c[3] = 0.0f;
    Mat d;
    stages::wta(vol, size, range, false, d);
    EXPECT_EQ(d.at<float>(0, 5), 1.0f);
    EXPECT_EQ(d.at<float>(0, 1), 0.0f);  // tie -> smallest; d = 3 excluded
    stages::wta(vol, size, range, true, d);
    const float expected = 1.0f + (0.5f - 0.3f) / (2.0f * (0.5f + 0.3f - 2.0f * 0.2f));
    EXPECT_FLOAT_EQ(d.at<float>(0, 5), expected);
    EXPECT_EQ(d.at<float>(0, 1), 0.0f);  // minimum at the range's end: no refinement

    // Pixels that cannot match anything (x < minDisparity) get minDisparity - 1.
    stages::DisparityRange shifted{ 3, 2 };
    Mat vol2(1, size.width * 2, CV_32F, Scalar(0.5f)), d2;
    stages::wta(vol2, size, shifted, true, d2);
    EXPECT_EQ(d2.at<float>(0, 0), 2.0f);
    EXPECT_EQ(d2.at<float>(0, 2), 2.0f);
    EXPECT_EQ(d2.at<float>(0, 3), 3.0f);
}

// The WTA's confidence (CONFIDENCE of cl/wta.cl): identical to the reference on every case, and
// the disparities are those of the plain kernel.
TEST_P(WtaStage, PeakRatioIdenticalToReference)
{
    const StageCase c = GetParam();
    const int D = c.numDisparities;
    Mat vol(c.size.height, c.size.width * D, CV_32F);
    RNG(32).fill(vol, RNG::UNIFORM, 0.0f, 1.0f);
    stages::DisparityRange range{ c.minDisparity, D };
    Mat d, ratio, plain;
    stages::wta(vol, c.size, range, true, d, &ratio);
    stages::wta(vol, c.size, range, true, plain);
    EXPECT_EQ(dttest::maxAbsDiff(d, plain), 0) << c;
    UMat ud, uratio;
    stages::wta(vol.getUMat(ACCESS_READ), c.size, range, true, ud, &uratio);
    EXPECT_EQ(dttest::maxAbsDiff(d, ud.getMat(ACCESS_READ)), 0) << c;
    EXPECT_EQ(dttest::maxAbsDiff(ratio, uratio.getMat(ACCESS_READ)), 0) << c;
    double lo, hi;
    minMaxLoc(ratio, &lo, &hi);
    EXPECT_GE(lo, 0.0) << c;
    EXPECT_LE(hi, 1.0) << c;
    if (D >= 4) EXPECT_GT(hi, 0.0) << c;  // random costs: some winner stands out
}

TEST(WtaReference, PeakRatioAgainstTheRunnerUpTwoAway)
{
    // costs (k = 0..5) of one pixel at x = 5: winner k = 2 (0.2); its neighbours 0.25 and 0.3
    // are part of its minimum; the runner-up is k = 5 (0.4): 1 - 0.2/0.4 = 0.5
    const Size size(6, 1);
    const int D = 6;
    Mat vol(1, size.width * D, CV_32F, Scalar(1.0f));
    float* c = vol.ptr<float>(0) + 5 * D;
    const float costs[D] = { 0.9f, 0.25f, 0.2f, 0.3f, 0.8f, 0.4f };
    std::copy(costs, costs + D, c);
    // x = 1: only k = 0, 1 are inside: no runner-up two away, confidence 0
    c = vol.ptr<float>(0) + 1 * D;
    c[0] = 0.1f;
    c[1] = 0.5f;
    Mat d, ratio;
    stages::wta(vol, size, stages::DisparityRange{ 0, D }, false, d, &ratio);
    EXPECT_EQ(d.at<float>(0, 5), 2.0f);
    EXPECT_EQ(ratio.at<float>(0, 5), 1.0f - 0.2f / 0.4f);
    EXPECT_EQ(ratio.at<float>(0, 1), 0.0f);
    EXPECT_EQ(stages::peakRatio(0.0f, 0.0f), 0.0f);  // flat costs
    EXPECT_EQ(stages::runnerUpCost(costs, 0, 5, 2), 0.4f);
    EXPECT_EQ(stages::runnerUpCost(costs, 1, 3, 2), std::numeric_limits<float>::infinity());
}
