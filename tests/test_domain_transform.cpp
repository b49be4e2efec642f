// SPDX-License-Identifier: Apache-2.0
// Stage 3 (domain transform): OpenCL against the C++ reference, and the filter's properties.
#include "stage_cases.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

namespace {

Mat randomVolume(Size size, int D, uint64_t seed)
{
    Mat v(size.height, size.width * D, CV_32F);
    RNG(seed).fill(v, RNG::UNIFORM, 0.0f, 1.0f);
    return v;
}

Mat randomWeights(Size size, uint64_t seed)
{
    Mat w(size, CV_32F);
    RNG(seed).fill(w, RNG::UNIFORM, 0.0f, 1.0f);
    return w;
}

// Straightforward transcription of the four passes, slice by slice, for the reference itself.
Mat naiveDT(const Mat& vol, const Mat& wh, const Mat& wv, int D)
{
    Mat v = vol.clone();
    const int h = wh.rows, w = wh.cols;
    auto at = [&](int y, int x, int k) -> float& { return v.at<float>(y, x * D + k); };
    for (int k = 0; k < D; ++k)
    {
        for (int y = 0; y < h; ++y)
        {
            for (int x = 1; x < w; ++x)
                at(y, x, k) = at(y, x, k) + wh.at<float>(y, x) * (at(y, x - 1, k) - at(y, x, k));
            for (int x = w - 2; x >= 0; --x)
                at(y, x, k) =
                    at(y, x, k) + wh.at<float>(y, x + 1) * (at(y, x + 1, k) - at(y, x, k));
        }
        for (int x = 0; x < w; ++x)
        {
            for (int y = 1; y < h; ++y)
                at(y, x, k) = at(y, x, k) + wv.at<float>(y, x) * (at(y - 1, x, k) - at(y, x, k));
            for (int y = h - 2; y >= 0; --y)
                at(y, x, k) =
                    at(y, x, k) + wv.at<float>(y + 1, x) * (at(y + 1, x, k) - at(y, x, k));
        }
    }
    return v;
}

}  // namespace

class DomainTransformStage : public dttest::OclStageTest,
                             public ::testing::WithParamInterface<StageCase>
{};
using DomainTransformOcl = dttest::OclStageTest;

TEST_P(DomainTransformStage, OpenCLMatchesReference)
{
    const StageCase c = GetParam();
    const int D = c.numDisparities;
    Mat vol = randomVolume(c.size, D, 11), wh = randomWeights(c.size, 12),
        wv = randomWeights(c.size, 13);
    for (int iterations : { 1, 2 })
    {
        Mat ref = vol.clone();
        stages::domainTransform(ref, wh, wv, D, iterations);
        UMat u = vol.getUMat(ACCESS_READ).clone(), uwh = wh.getUMat(ACCESS_READ),
             uwv = wv.getUMat(ACCESS_READ);
        stages::domainTransform(u, uwh, uwv, D, iterations);
        // The same operations in the same order with contraction off: tight tolerance (1e-6
        // relative) allows only for a device that flushes denormals.
        EXPECT_LE(dttest::maxRelDiff(ref, u.getMat(ACCESS_READ)), 1e-6)
            << c << " it " << iterations;
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, DomainTransformStage,
                         ::testing::ValuesIn(dttest::stageCases()));

TEST(DomainTransformReference, MatchesNaivePassOrder)
{
    const Size size(23, 17);
    const int D = 5;
    Mat vol = randomVolume(size, D, 1), wh = randomWeights(size, 2), wv = randomWeights(size, 3);
    Mat ref = vol.clone();
    stages::domainTransform(ref, wh, wv, D, 1);
    EXPECT_EQ(dttest::maxAbsDiff(ref, naiveDT(vol, wh, wv, D)), 0);
}

TEST_F(DomainTransformOcl, ZeroWeightsAreIdentityAndConstantsStay)
{
    const Size size(29, 13);
    const int D = 3;
    Mat vol = randomVolume(size, D, 5), zero = Mat::zeros(size, CV_32F);
    Mat ref = vol.clone();
    stages::domainTransform(ref, zero, zero, D, 1);
    EXPECT_EQ(dttest::maxAbsDiff(ref, vol), 0);
    UMat u = vol.getUMat(ACCESS_READ).clone(), uz = zero.getUMat(ACCESS_READ);
    stages::domainTransform(u, uz, uz, D, 1);
    EXPECT_EQ(dttest::maxAbsDiff(u.getMat(ACCESS_READ), vol), 0);

    Mat constant(size.height, size.width * D, CV_32F, Scalar(0.37f)), w = randomWeights(size, 9);
    Mat c2 = constant.clone();
    stages::domainTransform(c2, w, w, D, 2);
    EXPECT_EQ(dttest::maxAbsDiff(c2, constant), 0);
    UMat uc = constant.getUMat(ACCESS_READ).clone(), uw = w.getUMat(ACCESS_READ);
    stages::domainTransform(uc, uw, uw, D, 2);
    EXPECT_EQ(dttest::maxAbsDiff(uc.getMat(ACCESS_READ), constant), 0);
}

TEST_F(DomainTransformOcl, StepEdgeWithZeroWeightDoesNotLeak)
{
    // Left half 0, right half 1, W = 0.9 everywhere except W_hor = 0 on the link at the step.
    const Size size(30, 8);
    const int D = 2, edge = 17;
    Mat vol(size.height, size.width * D, CV_32F);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            for (int k = 0; k < D; ++k) vol.at<float>(y, x * D + k) = x < edge ? 0.0f : 1.0f;
    Mat wh(size, CV_32F, Scalar(0.9f)), wv(size, CV_32F, Scalar(0.9f));
    wh.col(edge).setTo(0.0f);
    Mat ref = vol.clone();
    stages::domainTransform(ref, wh, wv, D, 1);
    EXPECT_EQ(dttest::maxAbsDiff(ref, vol), 0);
    UMat u = vol.getUMat(ACCESS_READ).clone(), uwh = wh.getUMat(ACCESS_READ),
         uwv = wv.getUMat(ACCESS_READ);
    stages::domainTransform(u, uwh, uwv, D, 1);
    EXPECT_EQ(dttest::maxAbsDiff(u.getMat(ACCESS_READ), vol), 0);
    // Without the zero, the step blurs: the test above is not vacuous.
    Mat blurred = vol.clone();
    Mat whFull(size, CV_32F, Scalar(0.9f));
    stages::domainTransform(blurred, whFull, wv, D, 1);
    EXPECT_GT(blurred.at<float>(0, (edge - 1) * D), 0.1f);
}
