// SPDX-License-Identifier: Apache-2.0
// The edge CNN on a batch of two images (both views of a frame): every batched device layer
// equals the layer on each image alone bit for bit (both 3x3 kernels, outputs into views of a
// larger map), EdgeCnn::edgeWeightsPair equals two edgeWeights calls bit for bit and the C++
// reference within 1e-4, and the pipeline's batched weights give the disparities of the views
// computed one at a time.
#include "edge_cnn_cases.hpp"
#include "pipeline_cases.hpp"
#include "stage_cases.hpp"
#include "stages/edge_cnn.hpp"
#include "test_common.hpp"

using namespace cv;
using namespace cv::dt;

namespace {

// Number of values that differ (exact comparison).
int differing(const UMat& a, const UMat& b)
{
    EXPECT_EQ(a.size(), b.size());
    if (a.size() != b.size()) return -1;
    Mat ma = a.getMat(ACCESS_READ), mb = b.getMat(ACCESS_READ);
    return countNonZero(ma != mb);
}

struct BatchCase
{
    Size size;
    int cin, cout;
};

std::ostream& operator<<(std::ostream& os, const BatchCase& c)
{
    return os << c.size.width << "x" << c.size.height << " " << c.cin << "->" << c.cout;
}

const BatchCase kBatchCases[] = { { { 37, 23 }, 3, 5 },  { { 1, 1 }, 7, 16 }, { { 17, 9 }, 7, 16 },
                                  { { 33, 40 }, 16, 9 }, { { 5, 3 }, 3, 17 }, { { 2, 7 }, 1, 1 } };

// Image n of a batched map of `rowsPerImage` rows per image starting at row `first`.
UMat image(const UMat& m, int n, int rowsPerImage, int stride = 0, int first = 0)
{
    const int r0 = first + n * (stride ? stride : rowsPerImage);
    return m.rowRange(r0, r0 + rowsPerImage);
}

}  // namespace

using EdgeCnnBatchLayer = dttest::OclStageTest;

TEST_F(EdgeCnnBatchLayer, Conv3x3BatchEqualsSingleImages)
{
    for (const BatchCase& c : kBatchCases)
        for (int kernel : { cnn::CONV3X3_TILED, cnn::CONV3X3_VECTOR })
        {
            const int H = c.size.height, W = c.size.width;
            UMat in = dttest::randomWeights(2 * c.cin * H, W, 1, 1.0).getUMat(ACCESS_READ);
            UMat w = dttest::randomWeights(c.cout, c.cin * 9, 2, 0.3).getUMat(ACCESS_READ);
            UMat b = dttest::randomWeights(1, c.cout, 3, 0.2).getUMat(ACCESS_READ);
            UMat batched;
            cnn::conv3x3Relu(in, c.cin, w, b, batched, kernel, 2);
            ASSERT_EQ(batched.size(), Size(W, 2 * c.cout * H)) << c;
            for (int n = 0; n < 2; ++n)
            {
                UMat single;
                cnn::conv3x3Relu(image(in, n, c.cin * H), c.cin, w, b, single, kernel);
                EXPECT_EQ(differing(single, image(batched, n, c.cout * H)), 0)
                    << c << " kernel " << kernel << " image " << n;
            }
        }
}

// conv1x1 and resize write image n at row n * outImageRows of a
// view into a larger map, as the side outputs into their concatenation.
TEST_F(EdgeCnnBatchLayer, StridedOutputLayersEqualSingleImages)
{
    for (const BatchCase& c : kBatchCases)
    {
        const int H = c.size.height, W = c.size.width, first = 3, stride = c.cout * 2 * H + 5;
        UMat in = dttest::randomWeights(2 * c.cin * H, W, 4, 1.0).getUMat(ACCESS_READ);
        UMat w = dttest::randomWeights(c.cout, c.cin, 5, 0.5).getUMat(ACCESS_READ);
        UMat b = dttest::randomWeights(1, c.cout, 6, 0.2).getUMat(ACCESS_READ);
        for (int act : { cnn::ACT_NONE, cnn::ACT_SIGMOID_EXP })
        {
            UMat big(first + stride + c.cout * H, W, CV_32F, Scalar(7)), dense;
            UMat view = big.rowRange(first, first + stride + c.cout * H);
            cnn::conv1x1(in, c.cin, w, b, act, 2.5f, view, 2, stride);
            cnn::conv1x1(in, c.cin, w, b, act, 2.5f, dense, 2);
            ASSERT_EQ(dense.size(), Size(W, 2 * c.cout * H)) << c;
            for (int n = 0; n < 2; ++n)
            {
                UMat single;
                cnn::conv1x1(image(in, n, c.cin * H), c.cin, w, b, act, 2.5f, single);
                EXPECT_EQ(differing(single, image(big, n, c.cout * H, stride, first)), 0)
                    << c << " act " << act;
                EXPECT_EQ(differing(single, image(dense, n, c.cout * H)), 0) << c << " act " << act;
            }
            EXPECT_EQ(differing(big.rowRange(0, first), UMat(first, W, CV_32F, Scalar(7))), 0) << c;
        }
        const Size out(2 * W + 1, 2 * H);
        const int outRows = c.cin * out.height, outStride = outRows + 2;
        UMat big(outStride + outRows, out.width, CV_32F, Scalar(7));
        cnn::resizeBilinear(in, c.cin, out, big, 2, outStride);
        for (int n = 0; n < 2; ++n)
        {
            UMat single;
            cnn::resizeBilinear(image(in, n, c.cin * H), c.cin, out, single);
            EXPECT_EQ(differing(single, image(big, n, outRows, outStride)), 0) << c << " resize";
        }
    }
}

namespace {

std::shared_ptr<const EdgeCnn> network(bool fiveStages)
{
    const dttest::StTensors t =
        fiveStages ? dttest::randomEdgeCnn({ 4, 6, 8, 8, 8 }, { 1, 1, 2, 1, 1 }, 71)
                   : dttest::randomEdgeCnn({ 4, 6, 8 }, { 2, 2, 3 }, 72);
    return EdgeCnn::loadFromMemory(dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()),
                                   "batch-test");
}

}  // namespace

class EdgeCnnPair : public dttest::OclStageTest, public ::testing::WithParamInterface<bool>
{};

TEST_P(EdgeCnnPair, PairEqualsTwoSingleForwardsAndTheReference)
{
    const bool fiveStages = GetParam();
    const std::shared_ptr<const EdgeCnn> net = network(fiveStages);
    ASSERT_TRUE(net);
    std::vector<dttest::StageCase> cases = { { { 61, 47 }, 0, 1, 3, false },
                                             { { 33, 95 }, 0, 1, 1, true },
                                             { { 31, 32 }, 0, 1, 3, true } };
    if (!fiveStages)  // 3 stages: down to 7 pixels
        cases.insert(cases.end(), { { { 37, 23 }, 0, 1, 3, false },
                                    { { 7, 7 }, 0, 1, 3, true },
                                    { { 38, 21 }, 0, 1, 1, false } });
    for (const dttest::StageCase& c : cases)
    {
        Mat sa, sb;
        const Mat a = dttest::caseImage(c, 81, sa), b = dttest::caseImage(c, 82, sb);
        Mat rha, rva, rhb, rvb;
        net->edgeWeightsPair(a, b, rha, rva, rhb, rvb);
        const UMat ua = a.getUMat(ACCESS_READ), ub = b.getUMat(ACCESS_READ);
        for (int kernel : { cnn::CONV3X3_TILED, cnn::CONV3X3_VECTOR })
        {
            UMat ha, va, hb, vb, sha, sva, shb, svb;
            net->edgeWeightsPair(ua, ub, ha, va, hb, vb, kernel);
            net->edgeWeights(ua, sha, sva, kernel);
            net->edgeWeights(ub, shb, svb, kernel);
            EXPECT_EQ(differing(ha, sha), 0) << c << " kernel " << kernel;
            EXPECT_EQ(differing(va, sva), 0) << c << " kernel " << kernel;
            EXPECT_EQ(differing(hb, shb), 0) << c << " kernel " << kernel;
            EXPECT_EQ(differing(vb, svb), 0) << c << " kernel " << kernel;
            EXPECT_LE(dttest::maxRelDiff(rha, ha.getMat(ACCESS_READ)), 1e-4) << c;
            EXPECT_LE(dttest::maxRelDiff(rva, va.getMat(ACCESS_READ)), 1e-4) << c;
            EXPECT_LE(dttest::maxRelDiff(rhb, hb.getMat(ACCESS_READ)), 1e-4) << c;
            EXPECT_LE(dttest::maxRelDiff(rvb, vb.getMat(ACCESS_READ)), 1e-4) << c;
            EXPECT_GT(differing(ha, hb), 0) << c << ": two images, two results";
        }
    }
    // Two sizes or two types are no batch.
    UMat x(40, 40, CV_8UC3, Scalar::all(1)), y(40, 41, CV_8UC3, Scalar::all(1)), g(40, 40, CV_8UC1),
        o1, o2, o3, o4;
    EXPECT_THROW(net->edgeWeightsPair(x, y, o1, o2, o3, o4), cv::Exception);
    EXPECT_THROW(net->edgeWeightsPair(x, g, o1, o2, o3, o4), cv::Exception);
}

INSTANTIATE_TEST_SUITE_P(Depth, EdgeCnnPair, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                             return i.param ? "FiveStages" : "ThreeStages";
                         });

// The frame with the CNN and the left-right check: both views' weights in one batch give
// exactly the disparities of each view computed with its own edgeWeights call.
TEST_F(EdgeCnnBatchLayer, PipelinePairGivesTheDisparitiesOfSingleViews)
{
    const std::shared_ptr<const EdgeCnn> net = network(false);
    Mat l, r;
    dttest::shiftedPair(Size(97, 61), CV_8UC3, 5, 91, l, r);
    const UMat ul = l.getUMat(ACCESS_READ), ur = r.getUMat(ACCESS_READ);
    PipelineParams p = dttest::frameParams(16);
    p.medianSize = 0;  // the views' disparities are compared before it
    p.cnn = net.get();
    for (bool fused : { true, false })
    {
        p.fused = fused;
        std::vector<std::pair<std::string, bool>> marks;
        p.mark = [&](const char* stage, bool perView) { marks.emplace_back(stage, perView); };
        Buffers<UMat> buf, single;
        frameDisparity(ul, ur, p, buf);
        p.mark = nullptr;
        // One stage for both views' weights, with the left view's, not per view.
        int cnnMarks = 0;
        for (const auto& m : marks)
        {
            EXPECT_NE(m.first, "edge weights (CNN)");
            if (m.first == "edge weights (CNN, both views)")
            {
                ++cnnMarks;
                EXPECT_FALSE(m.second);
            }
        }
        EXPECT_EQ(cnnMarks, 1);
        UMat flipR, flipL, wh, wv;
        cv::flip(ur, flipR, 1);
        cv::flip(ul, flipL, 1);
        net->edgeWeights(flipR, wh, wv);
        EXPECT_EQ(differing(buf.wHorRight, wh), 0);
        EXPECT_EQ(differing(buf.wVertRight, wv), 0);
        UMat dLeft, dRight;
        viewDisparity(ul, ur, p, single, dLeft);
        viewDisparity(flipR, flipL, p, single, dRight, true);
        EXPECT_EQ(differing(buf.dispLeft, dLeft), 0) << "fused " << fused;
        EXPECT_EQ(differing(buf.dispView, dRight), 0) << "fused " << fused;
    }
}
