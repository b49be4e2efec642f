// SPDX-License-Identifier: Apache-2.0
// The edge CNN: every layer's OpenCL kernel against its C++ reference on awkward sizes, the
// reference against a naive double-precision transcription of docs/weights-format.md, and the
// whole network (OpenCL vs C++, F16 vs F32, channel order) from weights files the tests write.
#include "edge_cnn_cases.hpp"
#include "stage_cases.hpp"
#include "stages/edge_cnn.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

using namespace cv;
using namespace cv::dt;

namespace {

Mat randomMap(int channels, Size size, uint64_t seed, double lo = -1, double hi = 1)
{
    RNG rng(seed);
    Mat m(channels * size.height, size.width, CV_32F);
    rng.fill(m, RNG::UNIFORM, lo, hi);
    return m;
}

using dttest::randomWeights;

// max |a - b| relative to max(1, max |a|).
double relErr(const Mat& a, const Mat& b)
{
    EXPECT_EQ(a.size(), b.size());
    if (a.size() != b.size()) return 1e30;
    return cv::norm(a, b, NORM_INF) / std::max(1.0, cv::norm(a, NORM_INF));
}

std::string tempFile(const std::string& name)
{
    return cv::tempfile(("_" + name).c_str());
}

struct LayerCase
{
    Size size;
    int cin, cout;
    bool view;  // the input is a non-continuous view (its step differs from its width)
};

std::ostream& operator<<(std::ostream& os, const LayerCase& c)
{
    return os << c.size.width << "x" << c.size.height << " " << c.cin << "->" << c.cout
              << (c.view ? " view" : "");
}

std::vector<LayerCase> layerCases()
{
    return { { { 37, 23 }, 3, 5, false }, { { 1, 1 }, 7, 16, false }, { { 5, 3 }, 3, 5, true },
             { { 16, 8 }, 4, 8, false },  { { 17, 9 }, 7, 16, true }, { { 33, 40 }, 16, 9, false },
             { { 2, 2 }, 1, 1, false } };
}

// A view of `m` inside a wider matrix (so the UMat has a non-trivial step and offset).
Mat asView(const Mat& m, Mat& storage)
{
    storage.create(m.rows + 2, m.cols + 5, CV_32F);
    storage.setTo(Scalar(1e6));
    Mat v = storage(Rect(3, 1, m.cols, m.rows));
    m.copyTo(v);
    return v;
}

// The pixel widths the per-pixel layers run at (OPENCV_DT_FUSED_TUNING pixvec): the device's
// own (nullptr), the GPUs' 1 and a width between; the variable is unset again afterwards.
const char* const kPixelWidths[] = { nullptr, "pixvec=1", "pixvec=4" };
struct PixelWidth
{
    explicit PixelWidth(const char* v)
    {
        if (v) setenv("OPENCV_DT_FUSED_TUNING", v, 1);
    }
    ~PixelWidth() { unsetenv("OPENCV_DT_FUSED_TUNING"); }
};

}  // namespace

class EdgeCnnLayer : public dttest::OclStageTest, public ::testing::WithParamInterface<LayerCase>
{};

TEST_P(EdgeCnnLayer, Conv3x3ReluMatchesReference)
{
    const LayerCase c = GetParam();
    Mat in = randomMap(c.cin, c.size, 1), storage;
    if (c.view) in = asView(in, storage);
    Mat w = randomWeights(c.cout, c.cin * 9, 2, 0.3), b = randomWeights(1, c.cout, 3, 0.2);
    Mat ref;
    cnn::conv3x3Relu(in, c.cin, w, b, ref);
    ASSERT_EQ(ref.size(), Size(c.size.width, c.cout * c.size.height));
    // Both kernels, whichever the device would pick (the other is another device's choice).
    for (int kernel : { cnn::CONV3X3_AUTO, cnn::CONV3X3_TILED, cnn::CONV3X3_VECTOR })
    {
        UMat uout;
        cnn::conv3x3Relu(in.getUMat(ACCESS_READ), c.cin, w.getUMat(ACCESS_READ),
                         b.getUMat(ACCESS_READ), uout, kernel);
        EXPECT_LE(relErr(ref, uout.getMat(ACCESS_READ)), 1e-5) << c << " kernel " << kernel;
    }
    EXPECT_GT(cv::countNonZero(ref), 0) << c;
}

TEST_P(EdgeCnnLayer, Conv1x1MatchesReference)
{
    const LayerCase c = GetParam();
    Mat in = randomMap(c.cin, c.size, 4), storage;
    if (c.view) in = asView(in, storage);
    Mat w = randomWeights(c.cout, c.cin, 5, 0.5), b = randomWeights(1, c.cout, 6, 0.2);
    for (int act : { cnn::ACT_NONE, cnn::ACT_SIGMOID_EXP })
    {
        Mat ref;
        cnn::conv1x1(in, c.cin, w, b, act, 1.7f, ref);
        UMat uout;
        cnn::conv1x1(in.getUMat(ACCESS_READ), c.cin, w.getUMat(ACCESS_READ), b.getUMat(ACCESS_READ),
                     act, 1.7f, uout);
        EXPECT_LE(relErr(ref, uout.getMat(ACCESS_READ)), 1e-5) << c << " act " << act;
    }
}

TEST_P(EdgeCnnLayer, MaxPoolMatchesReference)
{
    const LayerCase c = GetParam();
    Mat in = randomMap(c.cout, c.size, 7), storage;
    if (c.view) in = asView(in, storage);
    Mat ref;
    cnn::maxPool2(in, c.cout, ref);
    ASSERT_EQ(ref.size(), Size(c.size.width / 2, c.cout * (c.size.height / 2)));
    if (ref.empty()) return;  // 1x1 pools to nothing
    for (const char* px : kPixelWidths)
    {
        PixelWidth width(px);
        UMat uout;
        cnn::maxPool2(in.getUMat(ACCESS_READ), c.cout, uout);
        EXPECT_EQ(cv::norm(ref, uout.getMat(ACCESS_READ), NORM_INF), 0.0)
            << c << " " << (px ? px : "");
    }
}

TEST_P(EdgeCnnLayer, ResizeMatchesReference)
{
    const LayerCase c = GetParam();
    Mat in = randomMap(c.cin, c.size, 8), storage;
    if (c.view) in = asView(in, storage);
    const Size targets[] = { { c.size.width * 2 + 1, c.size.height * 3 },
                             { (c.size.width + 1) / 2, (c.size.height + 1) / 2 },
                             { 37, 23 },
                             { 1, 1 } };
    for (Size t : targets)
    {
        Mat ref;
        cnn::resizeBilinear(in, c.cin, t, ref);
        for (const char* px : kPixelWidths)
        {
            PixelWidth width(px);
            UMat uout;
            cnn::resizeBilinear(in.getUMat(ACCESS_READ), c.cin, t, uout);
            EXPECT_LE(relErr(ref, uout.getMat(ACCESS_READ)), 1e-6)
                << c << " to " << t << " " << (px ? px : "");
        }
    }
}

TEST_P(EdgeCnnLayer, InputMatchesReference)
{
    const LayerCase c = GetParam();
    const float mean[3] = { 123.68f, 116.78f, 103.94f };
    for (int cn : { 1, 3 })
    {
        Mat storage;
        dttest::StageCase sc{ c.size, 0, 1, cn, c.view };
        Mat img = dttest::caseImage(sc, 9, storage);
        const int bgr[3] = { 0, 1, 2 }, rgb[3] = { 2, 1, 0 }, gray[3] = { 0, 0, 0 };
        const int* map = cn == 1 ? gray : (c.cin % 2 ? rgb : bgr);
        Mat ref;
        cnn::inputLayer(img, map, mean, 0.017f, ref);
        ASSERT_EQ(ref.size(), Size((c.size.width + 1) / 2, 3 * ((c.size.height + 1) / 2)));
        for (const char* px : kPixelWidths)
        {
            PixelWidth width(px);
            UMat uout;
            cnn::inputLayer(img.getUMat(ACCESS_READ), map, mean, 0.017f, uout);
            EXPECT_LE(relErr(ref, uout.getMat(ACCESS_READ)), 1e-6)
                << c << " cn " << cn << " " << (px ? px : "");
        }
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, EdgeCnnLayer, ::testing::ValuesIn(layerCases()));

// PyTorch F.interpolate(mode="bilinear", align_corners=False) values, computed by hand.
TEST(EdgeCnnReference, ResizeIsPyTorchAlignCornersFalse)
{
    Mat in = (Mat_<float>(1, 2) << 0.f, 1.f), out;
    cnn::resizeBilinear(in, 1, Size(4, 1), out);  // scale 0.5: src = -0.25, 0.25, 0.75, 1.25
    EXPECT_EQ(out.at<float>(0, 0), 0.0f);
    EXPECT_EQ(out.at<float>(0, 1), 0.25f);
    EXPECT_EQ(out.at<float>(0, 2), 0.75f);
    EXPECT_EQ(out.at<float>(0, 3), 1.0f);
    Mat in4 = (Mat_<float>(1, 4) << 0.f, 1.f, 2.f, 3.f), out2;
    cnn::resizeBilinear(in4, 1, Size(2, 1), out2);  // src = 0.5, 2.5 (no antialias)
    EXPECT_EQ(out2.at<float>(0, 0), 0.5f);
    EXPECT_EQ(out2.at<float>(0, 1), 2.5f);
    Mat in3 = (Mat_<float>(1, 3) << 0.f, 3.f, 6.f), out3;
    cnn::resizeBilinear(in3, 1, Size(2, 1), out3);  // scale 1.5: src = 0.25, 1.75
    EXPECT_FLOAT_EQ(out3.at<float>(0, 0), 0.75f);
    EXPECT_FLOAT_EQ(out3.at<float>(0, 1), 5.25f);
}

// ---- a naive transcription of the spec, in double ---------------------------------------------
namespace {

using Planes = std::vector<std::vector<std::vector<double>>>;  // [c][y][x]

Planes planes(int c, int h, int w)
{
    return Planes(size_t(c),
                  std::vector<std::vector<double>>(size_t(h), std::vector<double>(size_t(w), 0.0)));
}

Planes naiveResize(const Planes& in, int oh, int ow)
{
    const int C = int(in.size()), H = int(in[0].size()), W = int(in[0][0].size());
    Planes out = planes(C, oh, ow);
    auto src = [](int d, int n, int o, int& i0, int& i1, double& l) {
        double s = (d + 0.5) * double(n) / double(o) - 0.5;
        s = std::min(std::max(s, 0.0), double(n - 1));
        i0 = int(std::floor(s));
        i1 = std::min(i0 + 1, n - 1);
        l = s - i0;
    };
    for (int c = 0; c < C; ++c)
        for (int y = 0; y < oh; ++y)
            for (int x = 0; x < ow; ++x)
            {
                int y0, y1, x0, x1;
                double ly, lx;
                src(y, H, oh, y0, y1, ly);
                src(x, W, ow, x0, x1, lx);
                const auto& p = in[size_t(c)];
                out[size_t(c)][size_t(y)][size_t(x)] =
                    (1 - ly) *
                        ((1 - lx) * p[size_t(y0)][size_t(x0)] + lx * p[size_t(y0)][size_t(x1)]) +
                    ly * ((1 - lx) * p[size_t(y1)][size_t(x0)] + lx * p[size_t(y1)][size_t(x1)]);
            }
    return out;
}

double tv(const dttest::StTensor& t, std::initializer_list<int> idx)
{
    size_t k = 0, i = 0;
    for (int v : idx) k = k * size_t(t.shape[i++]) + size_t(v);
    return t.values[k];
}

// W_hor, W_vert of an RGB-model network on a BGR image, straight from the definition.
void naiveNetwork(const dttest::StTensors& t, int S, const double mean[3], double scale,
                  double sigma, const Mat& img, Mat& wHor, Mat& wVert)
{
    const int H = img.rows, W = img.cols, h2 = (H + 1) / 2, w2 = (W + 1) / 2;
    Planes x = planes(3, H, W);
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < H; ++y)
            for (int i = 0; i < W; ++i)
                x[size_t(c)][size_t(y)][size_t(i)] = (img.at<Vec3b>(y, i)[2 - c] - mean[c]) * scale;
    x = naiveResize(x, h2, w2);
    Planes concat;
    for (int s = 1; s <= S; ++s)
    {
        if (s > 1)
        {
            const int C = int(x.size()), ph = int(x[0].size()) / 2, pw = int(x[0][0].size()) / 2;
            Planes p = planes(C, ph, pw);
            for (int c = 0; c < C; ++c)
                for (int y = 0; y < ph; ++y)
                    for (int i = 0; i < pw; ++i)
                        p[size_t(c)][size_t(y)][size_t(i)] =
                            std::max(std::max(x[size_t(c)][size_t(2 * y)][size_t(2 * i)],
                                              x[size_t(c)][size_t(2 * y)][size_t(2 * i + 1)]),
                                     std::max(x[size_t(c)][size_t(2 * y + 1)][size_t(2 * i)],
                                              x[size_t(c)][size_t(2 * y + 1)][size_t(2 * i + 1)]));
            x = p;
        }
        for (int l = 1; t.count(cv::format("stage%d.conv%d.weight", s, l)); ++l)
        {
            const auto& wt = t.at(cv::format("stage%d.conv%d.weight", s, l));
            const auto& bt = t.at(cv::format("stage%d.conv%d.bias", s, l));
            const int O = int(wt.shape[0]), I = int(wt.shape[1]), h = int(x[0].size()),
                      w = int(x[0][0].size());
            Planes o = planes(O, h, w);
            for (int oc = 0; oc < O; ++oc)
                for (int y = 0; y < h; ++y)
                    for (int i = 0; i < w; ++i)
                    {
                        double a = bt.values[size_t(oc)];
                        for (int ic = 0; ic < I; ++ic)
                            for (int dy = 0; dy < 3; ++dy)
                                for (int dx = 0; dx < 3; ++dx)
                                {
                                    const int sy = y + dy - 1, sx = i + dx - 1;
                                    if (sy < 0 || sy >= h || sx < 0 || sx >= w) continue;
                                    a += tv(wt, { oc, ic, dy, dx }) *
                                         x[size_t(ic)][size_t(sy)][size_t(sx)];
                                }
                        o[size_t(oc)][size_t(y)][size_t(i)] = std::max(a, 0.0);
                    }
            x = o;
        }
        const auto& wt = t.at(cv::format("side%d.weight", s));
        const auto& bt = t.at(cv::format("side%d.bias", s));
        const int h = int(x[0].size()), w = int(x[0][0].size());
        Planes side = planes(8, h, w);
        for (int oc = 0; oc < 8; ++oc)
            for (int y = 0; y < h; ++y)
                for (int i = 0; i < w; ++i)
                {
                    double a = bt.values[size_t(oc)];
                    for (size_t ic = 0; ic < x.size(); ++ic)
                        a += tv(wt, { oc, int(ic), 0, 0 }) * x[ic][size_t(y)][size_t(i)];
                    side[size_t(oc)][size_t(y)][size_t(i)] = a;
                }
        side = naiveResize(side, h2, w2);
        concat.insert(concat.end(), side.begin(), side.end());
    }
    const auto& fw = t.at("fuse.weight");
    const auto& fb = t.at("fuse.bias");
    Planes wmap = planes(2, h2, w2);
    for (int oc = 0; oc < 2; ++oc)
        for (int y = 0; y < h2; ++y)
            for (int i = 0; i < w2; ++i)
            {
                double a = fb.values[size_t(oc)];
                for (size_t ic = 0; ic < concat.size(); ++ic)
                    a += tv(fw, { oc, int(ic), 0, 0 }) * concat[ic][size_t(y)][size_t(i)];
                const double e = 1.0 / (1.0 + std::exp(-a));
                wmap[size_t(oc)][size_t(y)][size_t(i)] = std::exp(-sigma * e);
            }
    wmap = naiveResize(wmap, H, W);
    wHor.create(H, W, CV_32F);
    wVert.create(H, W, CV_32F);
    for (int y = 0; y < H; ++y)
        for (int i = 0; i < W; ++i)
        {
            wHor.at<float>(y, i) = float(wmap[0][size_t(y)][size_t(i)]);
            wVert.at<float>(y, i) = float(wmap[1][size_t(y)][size_t(i)]);
        }
}

}  // namespace

TEST(EdgeCnnReference, MatchesNaiveTranscription)
{
    // 11x9 -> half 6x5 -> pooled 3x2 -> 1x1: odd sizes everywhere.
    const dttest::StTensors t = dttest::randomEdgeCnn({ 2, 3, 4 }, { 1, 2, 1 }, 11);
    const Mat img = dttest::randomImage(Size(11, 9), CV_8UC3, 12);
    const std::vector<uchar> bytes = dttest::safetensorsBytes(t, dttest::edgeCnnMetadata());
    auto net = EdgeCnn::loadFromMemory(bytes, "naive.safetensors");
    Mat wh, wv, nh, nv;
    net->edgeWeights(img, wh, wv);
    const double mean[3] = { 123.68, 116.78, 103.94 };
    naiveNetwork(t, 3, mean, 0.017, 2.5, img, nh, nv);
    EXPECT_LE(dttest::maxRelDiff(nh, wh), 1e-5);
    EXPECT_LE(dttest::maxRelDiff(nv, wv), 1e-5);
    double lo, hi;
    cv::minMaxLoc(nh, &lo, &hi);
    EXPECT_LT(lo, hi);  // the weights are not constant, so the comparison means something
}

// ---- the whole network -------------------------------------------------------------------------
class EdgeCnnNetwork : public dttest::OclStageTest
{};

namespace {

// The C++ and the OpenCL network on the image of case `c` agree within 1e-4; the C++ weights.
void expectPathsAgree(const EdgeCnn& net, const dttest::StageCase& c, uint64_t seed, Mat& wh,
                      Mat& wv)
{
    Mat storage;
    Mat img = dttest::caseImage(c, seed, storage);
    net.edgeWeights(img, wh, wv);
    ASSERT_EQ(wh.size(), img.size());
    ASSERT_EQ(wh.type(), CV_32F);
    ASSERT_EQ(wv.size(), img.size());
    UMat uwh, uwv;
    net.edgeWeights(img.getUMat(ACCESS_READ), uwh, uwv);
    ASSERT_EQ(uwh.size(), img.size());
    EXPECT_LE(dttest::maxRelDiff(wh, uwh.getMat(ACCESS_READ)), 1e-4) << c;
    EXPECT_LE(dttest::maxRelDiff(wv, uwv.getMat(ACCESS_READ)), 1e-4) << c;
}

}  // namespace

TEST_F(EdgeCnnNetwork, OpenCLMatchesReferenceFromFile)
{
    const std::string path = tempFile("edge_cnn.safetensors");
    const dttest::StTensors t = dttest::randomEdgeCnn({ 4, 6, 8 }, { 2, 2, 3 }, 21);
    dttest::writeSafetensors(path, t, dttest::edgeCnnMetadata());
    auto net = EdgeCnn::load(path);
    std::remove(path.c_str());
    ASSERT_TRUE(net);
    int64_t params = 0;
    for (const auto& kv : t) params += int64_t(kv.second.values.size());
    EXPECT_EQ(net->architecture(), "test-hed");
    EXPECT_EQ(net->source(), path);
    EXPECT_EQ(net->metadata().at("alpha"), "0.3");
    EXPECT_NE(net->info().find("3 stages"), std::string::npos) << net->info();
    EXPECT_NE(net->info().find("4/6/8"), std::string::npos) << net->info();
    EXPECT_NE(net->info().find(path), std::string::npos) << net->info();
    EXPECT_NE(net->info().find(std::to_string(params)), std::string::npos) << net->info();
    EXPECT_NE(net->info().find("sigma 2.5,"), std::string::npos) << net->info();  // the file's

    for (dttest::StageCase c : { dttest::StageCase{ { 37, 23 }, 0, 1, 3, false },
                                 dttest::StageCase{ { 38, 21 }, 0, 1, 1, true },
                                 dttest::StageCase{ { 7, 7 }, 0, 1, 3, true },
                                 dttest::StageCase{ { 161, 97 }, 0, 1, 3, false } })
    {
        Mat wh, wv;
        ASSERT_NO_FATAL_FAILURE(expectPathsAgree(*net, c, 22, wh, wv));
        double lo, hi;
        cv::minMaxLoc(wh, &lo, &hi);
        EXPECT_GE(lo, std::exp(-2.5) - 1e-6) << c;
        EXPECT_LE(hi, 1.0) << c;
    }
    // Too small for 3 stages (the third stage would be empty).
    Mat tiny(6, 6, CV_8UC3, Scalar::all(9)), a, b;
    EXPECT_THROW(net->edgeWeights(tiny, a, b), cv::Exception);
}

// A prior model (metadata prior = "classical"): W = W_classical^s with s = sigma * sigmoid(z).
// With the fuse layer at zero, s = 1 and the weights are the classical ones on both paths (the
// trainer's residual experiment starts there); with a trained-looking fuse the paths agree, the
// pair equals the single passes, and the file's prior parameters are checked.
TEST_F(EdgeCnnNetwork, PriorModelRefinesTheClassicalWeights)
{
    dttest::StTensors t = dttest::randomEdgeCnn({ 4, 6 }, { 1, 2 }, 71);
    dttest::StMetadata meta = dttest::edgeCnnMetadata();
    meta["sigma"] = "2";
    meta["prior"] = "classical";
    meta["prior_sigma_spatial"] = "45";
    meta["prior_sigma_color"] = "70";
    std::fill(t["fuse.weight"].values.begin(), t["fuse.weight"].values.end(), 0.0f);
    std::fill(t["fuse.bias"].values.begin(), t["fuse.bias"].values.end(), 0.0f);
    auto flat = EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t, meta), "prior.safetensors");
    EXPECT_NE(flat->info().find("refining the classical weights"), std::string::npos)
        << flat->info();
    for (dttest::StageCase c : { dttest::StageCase{ { 37, 23 }, 0, 1, 3, true },
                                 dttest::StageCase{ { 40, 31 }, 0, 1, 1, false } })
    {
        Mat storage, ch, cv, wh, wv;
        Mat img = dttest::caseImage(c, 72, storage);
        stages::edgeWeights(img, 45.0f, 70.0f, ch, cv);
        flat->edgeWeights(img, wh, wv);
        EXPECT_LE(dttest::maxRelDiff(ch, wh), 1e-5) << c;
        EXPECT_LE(dttest::maxRelDiff(cv, wv), 1e-5) << c;
        UMat uwh, uwv;
        flat->edgeWeights(img.getUMat(ACCESS_READ), uwh, uwv);
        EXPECT_LE(dttest::maxRelDiff(ch, uwh.getMat(ACCESS_READ)), 1e-5) << c;
        EXPECT_LE(dttest::maxRelDiff(cv, uwv.getMat(ACCESS_READ)), 1e-5) << c;
    }
    RNG rng(73);
    t["fuse.weight"] = dttest::randomTensor(rng, { 2, 16, 1, 1 }, 0.5);
    t["fuse.bias"] = dttest::randomTensor(rng, { 2 }, 0.3);
    auto net = EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t, meta), "prior.safetensors");
    const dttest::StageCase c{ { 61, 35 }, 0, 1, 3, false };
    Mat wh, wv, storage, ch, cv;
    ASSERT_NO_FATAL_FAILURE(expectPathsAgree(*net, c, 74, wh, wv));
    stages::edgeWeights(dttest::caseImage(c, 74, storage), 45.0f, 70.0f, ch, cv);
    EXPECT_GT(dttest::maxRelDiff(ch, wh), 1e-2) << "the exponents do not act";
    EXPECT_EQ(cv::norm(wh.col(0), NORM_INF), 0) << "no left neighbour: weight 0";
    EXPECT_EQ(cv::norm(wv.row(0), NORM_INF), 0) << "no upper neighbour: weight 0";
    Mat ia = dttest::caseImage(c, 75, storage).clone(),
        ib = dttest::caseImage(c, 76, storage).clone();
    UMat a1, a2, b1, b2, p1, p2, q1, q2;
    net->edgeWeights(ia.getUMat(ACCESS_READ), a1, a2);
    net->edgeWeights(ib.getUMat(ACCESS_READ), b1, b2);
    net->edgeWeightsPair(ia.getUMat(ACCESS_READ), ib.getUMat(ACCESS_READ), p1, p2, q1, q2);
    EXPECT_EQ(cv::norm(a1, p1, NORM_INF) + cv::norm(a2, p2, NORM_INF), 0);
    EXPECT_EQ(cv::norm(b1, q1, NORM_INF) + cv::norm(b2, q2, NORM_INF), 0);

    auto expectRejected = [&](const dttest::StMetadata& m, const std::string& needle) {
        try
        {
            EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t, m), "bad.safetensors");
            ADD_FAILURE() << "accepted: " << needle;
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.msg.find(needle), std::string::npos) << e.msg;
        }
    };
    dttest::StMetadata bad = meta;
    bad["prior"] = "sobel";
    expectRejected(bad, "metadata 'prior' = 'sobel'");
    bad = meta;
    bad.erase("prior_sigma_color");
    expectRejected(bad, "prior_sigma_color");
    bad = meta;
    bad["prior_sigma_spatial"] = "-3";
    expectRejected(bad, "prior_sigma_spatial");
}

TEST(EdgeCnnFile, F16MatchesF32)
{
    dttest::StTensors t = dttest::randomEdgeCnn({ 4, 6 }, { 2, 1 }, 31);
    // Round every value to half, so the F32 and F16 files hold the same network.
    for (auto& kv : t)
    {
        Mat f(1, int(kv.second.values.size()), CV_32F, kv.second.values.data()), h;
        f.convertTo(h, CV_16F);
        h.convertTo(f, CV_32F);
    }
    dttest::StTensors t16 = t;
    for (auto& kv : t16) kv.second.dtype = "F16";
    t16["fuse.bias"].dtype = "F32";  // dtypes may be mixed
    auto n32 =
        EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()), "f32");
    auto n16 =
        EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t16, dttest::edgeCnnMetadata()), "f16");
    Mat img = dttest::randomImage(Size(29, 17), CV_8UC3, 32), h32, v32, h16, v16;
    n32->edgeWeights(img, h32, v32);
    n16->edgeWeights(img, h16, v16);
    EXPECT_EQ(cv::norm(h32, h16, NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(v32, v16, NORM_INF), 0.0);
}

TEST(EdgeCnnFile, ChannelOrderAndGray)
{
    // An RGB model equals a BGR model whose first layer and mean are permuted accordingly.
    const dttest::StTensors rgb = dttest::randomEdgeCnn({ 4, 5 }, { 1, 1 }, 41);
    dttest::StTensors bgr = rgb;
    dttest::StTensor& w = bgr["stage1.conv1.weight"];
    const dttest::StTensor& w0 = rgb.at("stage1.conv1.weight");
    for (int o = 0; o < 4; ++o)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 9; ++k)
                w.values[size_t((o * 3 + c) * 9 + k)] = w0.values[size_t((o * 3 + 2 - c) * 9 + k)];
    dttest::StMetadata mb = dttest::edgeCnnMetadata();
    mb["channel_order"] = "BGR";
    mb["mean"] = "103.94,116.78,123.68";
    auto nr =
        EdgeCnn::loadFromMemory(dttest::safetensorsBytes(rgb, dttest::edgeCnnMetadata()), "rgb");
    auto nb = EdgeCnn::loadFromMemory(dttest::safetensorsBytes(bgr, mb), "bgr");
    Mat img = dttest::randomImage(Size(23, 14), CV_8UC3, 42), hr, vr, hb, vb;
    nr->edgeWeights(img, hr, vr);
    nb->edgeWeights(img, hb, vb);
    EXPECT_LE(dttest::maxRelDiff(hr, hb), 1e-5);
    EXPECT_LE(dttest::maxRelDiff(vr, vb), 1e-5);
    // 8UC1 is replicated to 3 channels.
    Mat gray = dttest::randomImage(Size(23, 14), CV_8UC1, 43), gray3, hg, vg, h3, v3;
    cv::merge(std::vector<Mat>{ gray, gray, gray }, gray3);
    nr->edgeWeights(gray, hg, vg);
    nr->edgeWeights(gray3, h3, v3);
    EXPECT_EQ(cv::norm(hg, h3, NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(vg, v3, NORM_INF), 0.0);
}
