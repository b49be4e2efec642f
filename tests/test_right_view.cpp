// SPDX-License-Identifier: Apache-2.0
// StereoDTMatcher::getRightDisparity: the right view's disparity in the convention of OpenCV's
// right matchers, fed with the left one to ximgproc's WLS filter (createDisparityWLSFilterGeneric).
#include "scenes.hpp"
#include "test_common.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/ximgproc/disparity_filter.hpp>

#include <cstdlib>

using namespace cv;
using namespace cv::dt;

namespace {

Ptr<StereoDTMatcher> matcher(int ndisp, int mode)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(ndisp);
    m->setExecutionMode(mode);
    return m;
}

// Middlebury 2001's right-view GT (data/middlebury2001/<scene>/disp_gt_right.pgm, 8 levels a
// pixel like the left one, 0 = unknown), as positive disparities in pixels.
Mat rightGroundTruth(const std::string& scene)
{
    Mat raw = imread(dttest::dataPath("middlebury2001/" + scene + "/disp_gt_right.pgm"),
                     IMREAD_UNCHANGED);
    CV_Assert(!raw.empty());
    Mat gt;
    raw.convertTo(gt, CV_32F, 1.0 / 8);
    return gt;
}

}  // namespace

// -d of the right view's disparity d, against the right GT; the same values as CV_16S (* 16)
// and on the C++ path (float storage: bit for bit).
TEST(RightView, NegatedRightDisparityMatchesTheRightGroundTruth)
{
    const dttest::Scene s = dttest::loadScene("middlebury2001", "venus");
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "half=0", 1), 0);
    Ptr<StereoDTMatcher> m = matcher(s.ndisp, StereoDTMatcher::EXEC_OPENCL);
    Mat d;
    Mat_<float> right32;
    Mat right16;
    m->compute(s.left, s.right, d);
    m->getRightDisparity(right32);
    m->getRightDisparity(right16);
    ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    ASSERT_EQ(right16.type(), CV_16S);
    ASSERT_EQ(right16.size(), s.left.size());
    Mat r16f;
    right16.convertTo(r16f, CV_32F, 1.0 / 16);
    EXPECT_LE(dttest::maxAbsDiff(r16f, right32), 1.0 / 32 + 1e-6);
    Ptr<StereoDTMatcher> ref = matcher(s.ndisp, StereoDTMatcher::EXEC_REFERENCE);
    Mat_<float> refRight;
    ref->compute(s.left, s.right, d);
    ref->getRightDisparity(refRight);
    // up to the classical edge weights' rounding (the device's exp, tests/test_edge_weights.cpp)
    EXPECT_LE(dttest::maxAbsDiff(refRight, right32), 1e-3);

    const Mat gt = rightGroundTruth("venus");
    Mat pos = -right32;  // positive disparities again; invalid ones (-(0 + ndisp)) become ndisp
    const double bad2 = dttest::badPercent(pos, gt, 2.0f);
    std::printf("[          ] venus right view: bad-2 %.2f%% against disp_gt_right\n", bad2);
    EXPECT_LE(bad2, 5.0);  // measured 4.39 % (no fill nor median on this view)
    // values within [-(min + num - 1), -min] or the invalid -(min + num)
    double lo, hi;
    minMaxLoc(right32, &lo, &hi);
    EXPECT_GE(lo, -double(s.ndisp));
    EXPECT_LE(hi, 0.0);
}

// ximgproc's WLS filter with confidence from both views (its own left-right check adds
// left + right, so the right view must be negative), with the parameters of ximgproc's
// disparity_filtering sample (lambda 8000, sigma 1.5) over the ROI that createDisparityWLSFilter
// gives a matcher of this range (columns x >= numDisparities + blockSize/2). On Middlebury 2001
// venus: the filter trusts most pixels (a wrong sign would make it trust none), 99.9 % of the
// filtered values lie in the range (the rest are the filter's own divisions by a smoothed
// confidence near 0: 38 pixels measured), and the bad-2 rate in the ROI is not above the input's
// (measured 0.85 % -> 0.32 %).
TEST(RightView, WlsFilterWithBothViewsIsValidAndNotWorse)
{
    const dttest::Scene s = dttest::loadScene("middlebury2001", "venus");
    Ptr<StereoDTMatcher> m = matcher(s.ndisp, StereoDTMatcher::EXEC_OPENCL);
    Mat left16, right16, filtered;
    m->compute(s.left, s.right, left16);
    m->getRightDisparity(right16);
    const int x0 = s.ndisp + m->getBlockSize() / 2;
    const Rect roi(x0, 0, s.left.cols - x0, s.left.rows);
    Ptr<ximgproc::DisparityWLSFilter> wls = ximgproc::createDisparityWLSFilterGeneric(true);
    wls->setLambda(8000.0);
    wls->setSigmaColor(1.5);
    wls->filter(left16, s.left, filtered, right16, roi);
    ASSERT_EQ(filtered.type(), CV_16S);
    ASSERT_EQ(filtered.size(), s.left.size());
    const Mat trust = wls->getConfidenceMap()(roi);
    const double trusted = double(countNonZero(trust > 0)) / double(trust.total());
    Mat in32, out32;
    left16(roi).convertTo(in32, CV_32F, 1.0 / 16);
    filtered(roi).convertTo(out32, CV_32F, 1.0 / 16);
    const double inRange =
        double(countNonZero((out32 >= 0.0f) & (out32 <= float(s.ndisp)))) / double(out32.total());
    const Mat gt = s.gt(roi);
    const double before = dttest::badPercent(in32, gt, 2.0f),
                 after = dttest::badPercent(out32, gt, 2.0f);
    std::printf("[          ] venus: WLS trusts %.1f%% of the ROI, %.3f%% of its values in range; "
                "bad-2 %.2f%% -> %.2f%%\n",
                100 * trusted, 100 * inRange, before, after);
    EXPECT_GE(trusted, 0.7);
    EXPECT_GE(inRange, 0.999);
    EXPECT_LE(after, before);
}

TEST(RightView, ErrorsBeforeComputeAndWithoutTheCheck)
{
    Mat l = dttest::randomImage(Size(60, 30), CV_8UC3, 8), d, r;
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(8);
    EXPECT_THROW(m->getRightDisparity(r), cv::Exception);
    m->setDisp12MaxDiff(-1);
    m->compute(l, l, d);
    dttest::expectError([&] { m->getRightDisparity(r); }, "disp12MaxDiff >= 0");
    m->setDisp12MaxDiff(1);
    m->compute(l, l, d);
    m->getRightDisparity(r);
    EXPECT_EQ(r.type(), CV_16S);
    Mat_<int> wrong;
    EXPECT_THROW(m->getRightDisparity(wrong), cv::Exception);
}
