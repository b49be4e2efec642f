// SPDX-License-Identifier: Apache-2.0
// Accuracy of StereoDTMatcher (classical weights, default parameters) on the real pairs bundled
// in data/, against OpenCV's StereoSGBM (MODE_SGBM_3WAY, invalid pixels filled) in the same test.
// Metrics: bad-1 / bad-2 = % of pixels with GT whose error exceeds 1 / 2 px; KITTI D1 = % whose
// error exceeds 3 px and 5% of the true disparity. Thresholds: the numbers this test measured
// (CV_32F output) plus a small margin; docs/results.md has the evaluation tool's tables, which
// score the CV_16S output and so differ in the second decimal.
#include "../tools/eval/evaluation.hpp"
#include "scenes.hpp"
#include "test_common.hpp"

#include <opencv2/calib3d.hpp>

using namespace cv;
using namespace cv::dt;

namespace {

Mat dtDisparity(const dttest::Scene& s, const String& weights = String())  // "": classical
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(s.ndisp, weights);
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    Mat_<float> d;
    m->compute(s.left, s.right, d);
    return d;
}

// StereoSGBM as the evaluation tool runs it (tools/eval: blockSize 5, P1/P2 = 8/32*cn*25, ...);
// invalid pixels take the smaller of the nearest valid disparities on their row (KITTI's
// background fill), so that every pixel counts.
Mat sgbmDisparity(const dttest::Scene& s)
{
    const eval::Method sgbm = eval::makeSGBMMethod(StereoSGBM::MODE_SGBM_3WAY);
    return eval::fillInvalidKitti(sgbm.run(s.left, s.right, s.ndisp));
}

struct Result
{
    double dt, sgbm;
};

Result evaluate(const dttest::Scene& s, float t, bool d1)
{
    Result r{ dttest::badPercent(dtDisparity(s), s.gt, t, d1),
              dttest::badPercent(sgbmDisparity(s), s.gt, t, d1) };
    std::printf("[          ] %-10s %s: StereoDTMatcher %.2f%%  SGBM_3WAY %.2f%%\n", s.name.c_str(),
                d1 ? "D1" : (t == 1 ? "bad-1" : "bad-2"), r.dt, r.sgbm);
    return r;
}

}  // namespace

TEST(Accuracy, Middlebury2001MeanBad1)
{
    double dt = 0, sgbm = 0;
    const char* names[] = { "tsukuba", "venus", "sawtooth", "bull",
                            "poster",  "barn1", "barn2",    "map" };
    for (const char* n : names)
    {
        Result r = evaluate(dttest::loadScene("middlebury2001", n), 1.0f, false);
        dt += r.dt / 8;
        sgbm += r.sgbm / 8;
    }
    std::printf(
        "[          ] Middlebury 2001 mean bad-1: StereoDTMatcher %.2f%%  SGBM_3WAY %.2f%%\n", dt,
        sgbm);
    EXPECT_LE(dt, 1.95);  // measured 1.77 (2.05 before the weighted median of the fill)
    EXPECT_LT(dt, sgbm);
}

TEST(Accuracy, Middlebury2003TeddyConesMeanBad2)
{
    Result teddy = evaluate(dttest::loadScene("middlebury2003", "teddy"), 2.0f, false);
    Result cones = evaluate(dttest::loadScene("middlebury2003", "cones"), 2.0f, false);
    const double dt = (teddy.dt + cones.dt) / 2, sgbm = (teddy.sgbm + cones.sgbm) / 2;
    std::printf("[          ] teddy/cones mean bad-2: StereoDTMatcher %.2f%%  SGBM_3WAY %.2f%%\n",
                dt, sgbm);
    EXPECT_LE(dt, 6.9);  // measured 6.56 (8.00 before the left edge's line and the weighted median)
    EXPECT_LT(dt, sgbm);
}

TEST(Accuracy, Kitti2015Frame46D1)
{
    Result r = evaluate(dttest::loadScene("kitti2015", "000046_10"), 3.0f, true);
    EXPECT_LE(r.dt, 3.55);  // measured 3.29 (3.79 before the weighted median of the fill)
    EXPECT_LT(r.dt, r.sgbm);
}

// The built-in model (models/edge_cnn_small.safetensors, trained by tools/train) on pairs it was
// not trained on. It beats the classical weights on KITTI only (models/README.md); the limits are
// its measured numbers plus a margin, so that a broken embedding or a wrong forward pass fails.
TEST(Accuracy, BuiltinModelOnHeldOutPairs)
{
    double bad2 = 0;
    for (const char* n : { "teddy", "cones" })
    {
        const dttest::Scene s = dttest::loadScene("middlebury2003", n);
        const double b = dttest::badPercent(dtDisparity(s, StereoDTMatcher::builtinWeights()), s.gt,
                                            2.0f, false);
        std::printf("[          ] %-10s bad-2: built-in model %.2f%%\n", n, b);
        bad2 += b / 2;
    }
    const dttest::Scene k = dttest::loadScene("kitti2015", "000046_10");
    const double d1 =
        dttest::badPercent(dtDisparity(k, StereoDTMatcher::builtinWeights()), k.gt, 3.0f, true);
    std::printf(
        "[          ] teddy/cones mean bad-2 %.2f%%, KITTI 000046 D1 %.2f%% (built-in model)\n",
        bad2, d1);
    EXPECT_LE(bad2, 7.35);  // measured 6.99 (classical: 6.56)
    EXPECT_LE(d1, 3.25);    // measured 3.08 (classical: 3.29)
}
