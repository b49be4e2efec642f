// SPDX-License-Identifier: Apache-2.0
// Parity with the trainer (tools/train): for a fixed exported model and a bundled crop (a 97x61
// piece of tsukuba, D = 16), tools/train/make_golden.py wrote the trainer's edge weights, cost
// volume slices, aggregated cost slices and winner-takes-all disparities into tests/data/golden:
// golden_* for a plain model, golden_prior_* for one refining the classical weights.
// The library must compute the same from the same files, on both paths: this is what makes a
// model trained in Python the model the C++ library runs. Limits (issue #5): weights and costs
// within 1e-4 relative, >= 99.5 % of the disparities identical.
#include "safetensors_reader.hpp"
#include "test_common.hpp"

#include "stages/edge_cnn.hpp"
#include "stages/stages.hpp"

#include <string>
#include <tuple>

using namespace cv;
using namespace cv::dt;

namespace {

const std::string kGoldenDir = std::string(OPENCV_DT_TESTS_DIR) + "/data/golden";
const std::string kModel = kGoldenDir + "/golden_model.safetensors";

std::string modelFile(const std::string& set)
{
    return kGoldenDir + "/" + set + "_model.safetensors";
}

struct Golden
{
    explicit Golden(const std::string& set = "golden") : set(set) {}
    std::string set;
    dttest::StFile f = dttest::readSafetensors(kGoldenDir + "/" + set + "_outputs.safetensors");
    Mat left = f.at("left").plane(), right = f.at("right").plane();
    int ndisp = std::stoi(f.metadata.at("ndisp"));
    float alpha = std::stof(f.metadata.at("alpha"));
    int census = std::stoi(f.metadata.at("census_window"));
    Mat slices = f.at("slice_index").values;
};

/** Slice k of a library volume (rows = h, cols = w * D, d innermost) as an h x w Mat. */
Mat volumeSlice(const Mat& volume, int D, int k)
{
    Mat s;
    extractChannel(volume.reshape(D), s, k);
    return s;
}

double identicalFraction(const Mat& a, const Mat& b)
{
    CV_Assert(a.size() == b.size() && a.type() == CV_32F && b.type() == CV_32F);
    return 1.0 - double(countNonZero(a != b)) / double(a.total());
}

/** Stages 1-4 with the model on Mats (C++ reference) or UMats (OpenCL), no subpixel. */
template <class M>
void runStages(const Golden& g, const EdgeCnn& cnn, Mat& wh, Mat& wv, Mat& raw, Mat& agg, Mat& disp)
{
    M l, r, gl, gr, cl, cr, vol, mwh, mwv, d;
    g.left.copyTo(l);
    g.right.copyTo(r);
    stages::DisparityRange range;
    range.numDisparities = g.ndisp;
    stages::grayscale(l, gl);
    stages::grayscale(r, gr);
    stages::census(gl, g.census, cl);
    stages::census(gr, g.census, cr);
    stages::costVolume(l, r, cl, cr, g.census, range, g.alpha, vol);
    vol.copyTo(raw);
    cnn.edgeWeights(l, mwh, mwv);
    stages::domainTransform(vol, mwh, mwv, g.ndisp, 1);
    stages::wta(vol, l.size(), range, false, d);
    mwh.copyTo(wh);
    mwv.copyTo(wv);
    vol.copyTo(agg);
    d.copyTo(disp);
}

class TrainingParity : public dttest::OclStageTest,
                       public ::testing::WithParamInterface<std::tuple<std::string, bool>>
{};

TEST_P(TrainingParity, LibraryComputesWhatTheTrainerComputed)
{
    const bool opencl = std::get<1>(GetParam());
    const Golden g(std::get<0>(GetParam()));
    ASSERT_EQ(g.left.type(), CV_8UC3);
    std::shared_ptr<const EdgeCnn> cnn = EdgeCnn::load(modelFile(g.set));
    EXPECT_EQ(cnn->info().find("refining the classical weights") != std::string::npos,
              g.set == "golden_prior");
    Mat wh, wv, raw, agg, disp;
    if (opencl)
        runStages<UMat>(g, *cnn, wh, wv, raw, agg, disp);
    else
        runStages<Mat>(g, *cnn, wh, wv, raw, agg, disp);

    // Column 0 of W_hor and row 0 of W_vert are never read by the domain transform.
    const Rect hor(1, 0, wh.cols - 1, wh.rows), vert(0, 1, wv.cols, wv.rows - 1);
    EXPECT_LE(dttest::maxRelDiff(wh(hor), g.f.at("w_hor").plane()(hor)), 1e-4);
    EXPECT_LE(dttest::maxRelDiff(wv(vert), g.f.at("w_vert").plane()(vert)), 1e-4);
    for (int i = 0; i < int(g.slices.total()); ++i)
    {
        const int k = g.slices.at<int>(i);
        EXPECT_LE(dttest::maxRelDiff(volumeSlice(raw, g.ndisp, k), g.f.at("cost_slices").plane(i)),
                  1e-4)
            << "raw cost, d = " << k;
        EXPECT_LE(
            dttest::maxRelDiff(volumeSlice(agg, g.ndisp, k), g.f.at("aggregated_slices").plane(i)),
            1e-4)
            << "aggregated cost, d = " << k;
    }
    EXPECT_GE(identicalFraction(disp, g.f.at("disparity").plane()), 0.995);
}

INSTANTIATE_TEST_SUITE_P(Paths, TrainingParity,
                         ::testing::Combine(::testing::Values("golden", "golden_prior"),
                                            ::testing::Values(false, true)),
                         [](const ::testing::TestParamInfo<std::tuple<std::string, bool>>& i) {
                             return std::get<0>(i.param) +
                                    (std::get<1>(i.param) ? "_OpenCL" : "_Cpp");
                         });

// The same through the public API: the matcher with the file, checks and filters off, returns
// the trainer's winner-takes-all disparities.
TEST(TrainingParityMatcher, MatcherReturnsTheTrainersDisparities)
{
    const Golden g;
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(g.ndisp, kModel);
    EXPECT_NEAR(m->getAlpha(), g.alpha, 1e-6);  // the file's training parameters are adopted
    EXPECT_EQ(m->getBlockSize(), g.census);
    m->setDisp12MaxDiff(-1);
    m->setMedianSize(0);
    m->setSubpixel(false);
    Mat disp;
    m->compute(g.left, g.right, disp);
    Mat d32;
    disp.convertTo(d32, CV_32F, 1.0 / 16);
    EXPECT_GE(identicalFraction(d32, g.f.at("disparity").plane()), 0.995);
}

}  // namespace
