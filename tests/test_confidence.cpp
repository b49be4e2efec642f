// SPDX-License-Identifier: Apache-2.0
// The confidence map (StereoDTMatcher::getConfidenceMap, stages::confidence): the device against
// the C++ reference, what it means on the bundled pairs with GT, and the API's rules.
#include "pipeline_cases.hpp"
#include "scenes.hpp"
#include "stage_cases.hpp"
#include "test_common.hpp"

#include <algorithm>
#include <cstdlib>
#include <numeric>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

namespace {

using dttest::expectError;

Ptr<StereoDTMatcher> confidentMatcher(int ndisp, int mode)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(ndisp);
    m->setExecutionMode(mode);
    m->setConfidenceEnabled(true);
    return m;
}

// The bad-2 rate (%) of the `fraction` most confident pixels with GT (ties in raster order).
struct Sparsification
{
    std::vector<float> conf;
    std::vector<char> bad;
    std::vector<int> order;  // most confident first

    Sparsification(const Mat& disp, const Mat& conf32, const Mat& gt)
    {
        for (int y = 0; y < gt.rows; ++y)
            for (int x = 0; x < gt.cols; ++x)
            {
                const float g = gt.at<float>(y, x);
                if (!(g > 0) || !std::isfinite(g)) continue;
                conf.push_back(conf32.at<float>(y, x));
                bad.push_back(std::abs(disp.at<float>(y, x) - g) > 2.0f);
            }
        order.resize(conf.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int a, int b) { return conf[a] > conf[b]; });
    }
    double bad2(double fraction) const
    {
        const size_t n = std::max<size_t>(1, size_t(fraction * double(order.size())));
        size_t b = 0;
        for (size_t i = 0; i < n; ++i) b += size_t(bad[order[i]]);
        return 100.0 * double(b) / double(n);
    }
};

}  // namespace

class ConfidenceStage : public dttest::OclStageTest, public ::testing::WithParamInterface<StageCase>
{};
using ConfidenceOcl = dttest::OclStageTest;

TEST_P(ConfidenceStage, OpenCLMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    Mat ratio(c.size, CV_32F), disp(c.size, CV_32F), labels(c.size, CV_8UC1);
    RNG rng(51);
    rng.fill(ratio, RNG::UNIFORM, 0.0f, 1.0f);
    // disparities around the range's invalid value, so that both kinds of pixels occur
    rng.fill(disp, RNG::UNIFORM, float(c.minDisparity) - 1.5f, float(c.minDisparity) + 2.0f);
    rng.fill(labels, RNG::UNIFORM, 0, 3);
    for (bool withLabels : { false, true })
    {
        Mat conf;
        stages::confidence(ratio, withLabels ? &labels : nullptr, disp, range, conf);
        UMat uconf, ulabels = labels.getUMat(ACCESS_READ);
        stages::confidence(ratio.getUMat(ACCESS_READ), withLabels ? &ulabels : nullptr,
                           disp.getUMat(ACCESS_READ), range, uconf);
        EXPECT_EQ(dttest::maxAbsDiff(conf, uconf.getMat(ACCESS_READ)), 0) << c;
        // 0 exactly where there is no disparity or (with labels) the check failed
        const Mat dropped = (disp < float(c.minDisparity) - 0.5f) |
                            (withLabels ? labels != 0 : Mat::zeros(c.size, CV_8U));
        EXPECT_EQ(countNonZero((conf != 0) & dropped), 0) << c;
        EXPECT_EQ(countNonZero((conf != ratio) & ~dropped), 0) << c;
    }
}

// lowConfidenceLabels: the correct pixels below the threshold become mismatches, every other
// label stays; the device's labels equal the reference's.
TEST_P(ConfidenceStage, LowConfidenceLabelsOpenCLMatchesReference)
{
    const StageCase c = GetParam();
    Mat ratio(c.size, CV_32F), labels(c.size, CV_8UC1);
    RNG rng(53);
    rng.fill(ratio, RNG::UNIFORM, 0.0f, 0.3f);
    rng.fill(labels, RNG::UNIFORM, 0, 3);
    for (float threshold : { 0.0f, 0.1f, 0.31f })
    {
        Mat out;
        stages::lowConfidenceLabels(labels, ratio, threshold, out);
        UMat uout;
        stages::lowConfidenceLabels(labels.getUMat(ACCESS_READ), ratio.getUMat(ACCESS_READ),
                                    threshold, uout);
        ASSERT_EQ(out.type(), CV_8UC1);
        EXPECT_EQ(dttest::maxAbsDiff(out, uout.getMat(ACCESS_READ)), 0) << c << threshold;
        const Mat low = (labels == stages::LABEL_CORRECT) & (ratio < threshold);
        EXPECT_EQ(countNonZero(low & (out != stages::LABEL_MISMATCH)), 0) << c << threshold;
        EXPECT_EQ(countNonZero(~low & (out != labels)), 0) << c << threshold;
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, ConfidenceStage, ::testing::ValuesIn(dttest::stageCases()));

// The whole frame with float storage (the documented override): the device's map equals the C++
// path's up to the classical edge weights' rounding (the device's exp may differ from std::exp
// by a few ulp, tests/test_edge_weights.cpp): every label alike and every ratio within 1e-5
// (measured 3.6e-7 on tsukuba); the stages themselves agree bit for bit (test_wta.cpp,
// test_fused.cpp, above). Turning the map on leaves the disparities as they were.
TEST(ConfidenceMatcher, OpenCLAndReferenceIdenticalOnARealPair)
{
    const dttest::Scene s = dttest::loadScene("middlebury2001", "tsukuba");
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "half=0", 1), 0);
    Mat dOcl, dRef, cOcl, cRef, dPlain;
    Ptr<StereoDTMatcher> ocl = confidentMatcher(s.ndisp, StereoDTMatcher::EXEC_OPENCL);
    ocl->compute(s.left, s.right, dOcl);
    ocl->getConfidenceMap(cOcl);
    ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    Ptr<StereoDTMatcher> ref = confidentMatcher(s.ndisp, StereoDTMatcher::EXEC_REFERENCE);
    ref->compute(s.left, s.right, dRef);
    ref->getConfidenceMap(cRef);
    ASSERT_EQ(cOcl.type(), CV_32F);
    ASSERT_EQ(cOcl.size(), s.left.size());
    EXPECT_EQ(dttest::maxAbsDiff(dOcl, dRef), 0);
    EXPECT_LE(dttest::maxAbsDiff(cOcl, cRef), 1e-5);
    EXPECT_EQ(countNonZero(cOcl == 0), countNonZero(cRef == 0));
    // the default (half storage) path: the disparities do not depend on the map
    Ptr<StereoDTMatcher> plain = StereoDTMatcher::create(s.ndisp);
    plain->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    plain->compute(s.left, s.right, dPlain);
    ocl->compute(s.left, s.right, dOcl);
    EXPECT_EQ(dttest::maxAbsDiff(dOcl, dPlain), 0);
    double lo, hi;
    minMaxLoc(cOcl, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
}

// What the map means, on every bundled pair with GT (data/index.json: Middlebury 2001 x 8,
// Middlebury 2003 teddy and cones, KITTI 2015 000046_10), the device's default path: the bad-2
// rate (error > 2 px) of the 50 % most confident pixels is at most half that of all pixels, and
// the sparsification curve (bad-2 of the most confident 10, 20, ..., 90 %) lies below random's
// (which keeps the rate of all pixels at every fraction).
TEST(ConfidenceMatcher, MostConfidentPixelsAreMoreAccurate)
{
    for (const cv::dt::eval::SceneInfo& info :
         cv::dt::eval::listIndexScenes(dttest::dataPath("index.json")))
    {
        const dttest::Scene s = dttest::loadScene(info.dataset, info.scene);
        Ptr<StereoDTMatcher> m = confidentMatcher(s.ndisp, StereoDTMatcher::EXEC_OPENCL);
        Mat_<float> d;
        Mat conf;
        m->compute(s.left, s.right, d);
        m->getConfidenceMap(conf);
        const Sparsification sp(d, conf, s.gt);
        const double all = sp.bad2(1.0), half = sp.bad2(0.5);
        std::printf("[          ] %-10s bad-2 all %.2f%%, most confident 50%% %.2f%%, curve",
                    s.name.c_str(), all, half);
        for (int f = 1; f <= 9; ++f) std::printf(" %.2f", sp.bad2(f / 10.0));
        std::printf("\n");
        EXPECT_LE(half, 0.5 * all) << s.name;
        for (int f = 1; f <= 9; ++f)
            EXPECT_LT(sp.bad2(f / 10.0), all) << s.name << " at " << f * 10 << " %";
    }
}

TEST(ConfidenceMatcher, ErrorsBeforeComputeAndWhenOff)
{
    Mat l = dttest::randomImage(Size(60, 30), CV_8UC3, 7), conf;
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(8);
    EXPECT_FALSE(m->getConfidenceEnabled());
    expectError([&] { m->getConfidenceMap(conf); },
                "call setConfidenceEnabled(true) before compute()");
    m->compute(l, l, conf);
    expectError([&] { m->getConfidenceMap(conf); }, "the confidence map is off");
    m->setConfidenceEnabled(true);
    expectError([&] { m->getConfidenceMap(conf); },
                "no confidence map yet");  // that compute() had it off
    for (int mode : { StereoDTMatcher::EXEC_OPENCL, StereoDTMatcher::EXEC_REFERENCE })
    {
        Mat d;
        m->setExecutionMode(mode);
        m->compute(l, l, d);
        m->getConfidenceMap(conf);
        EXPECT_EQ(conf.type(), CV_32F);
        EXPECT_EQ(conf.size(), l.size());
    }
    // bad input is rejected before anything runs: the last frame's map stays readable
    Mat bad(30, 61, CV_8UC3, Scalar::all(0)), d;
    EXPECT_THROW(m->compute(l, bad, d), cv::Exception);
    m->getConfidenceMap(conf);
    EXPECT_EQ(conf.size(), l.size());
}

TEST(ConfidenceMatcher, SavedAndRead)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(16);
    m->setConfidenceEnabled(true);
    FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    m->write(fs);
    const std::string text = fs.releaseAndGetString();
    EXPECT_NE(text.find("confidenceEnabled: 1"), std::string::npos) << text;
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    Ptr<StereoDTMatcher> r = StereoDTMatcher::create();
    r->read(in.root());
    EXPECT_TRUE(r->getConfidenceEnabled());
    FileStorage bad("%YAML:1.0\nconfidenceEnabled: yes\n", FileStorage::READ | FileStorage::MEMORY);
    expectError([&] { r->read(bad.root()); }, "'confidenceEnabled' must be an integer");
}
