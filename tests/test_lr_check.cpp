// SPDX-License-Identifier: Apache-2.0
// Stage 5 (left-right check, fill, median, output): OpenCL against the C++ reference, and rules.
#include "scenes.hpp"
#include "stage_cases.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

namespace {

// Random integer-ish disparity maps within the range, a few invalid pixels, some subpixel.
Mat randomDisparity(Size size, const stages::DisparityRange& r, uint64_t seed)
{
    RNG rng(seed);
    Mat d(size, CV_32F);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
        {
            // piecewise constant rows so that the check finds consistent pixels
            int base = r.minDisparity + int((x / 7 + y / 5) % r.numDisparities);
            float v = float(base) + (rng.uniform(0, 4) == 0 ? rng.uniform(-0.5f, 0.5f) : 0.0f);
            if (rng.uniform(0, 50) == 0) v = r.invalid();
            d.at<float>(y, x) = v;
        }
    return d;
}

}  // namespace

class LrCheckStage : public dttest::OclStageTest, public ::testing::WithParamInterface<StageCase>
{};

TEST_P(LrCheckStage, OpenCLMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    Mat dl = randomDisparity(c.size, range, 41), dr = randomDisparity(c.size, range, 42);
    // make a part of the right map consistent with the left one
    for (int y = 0; y < c.size.height; ++y)
        for (int x = 0; x < c.size.width; ++x)
        {
            float d = dl.at<float>(y, x);
            int xr = x - int(std::lround(d));
            if (d >= range.minDisparity && xr >= 0 && xr < c.size.width && (x + y) % 3)
                dr.at<float>(y, xr) = d;
        }
    for (float maxDiff : { 0.0f, 1.0f })
    {
        Mat lab, filled, med3, med5;
        stages::lrCheck(dl, dr, range, maxDiff, lab);
        stages::fillInvalid(dl, lab, range, filled);
        stages::medianFilter(filled, 3, range, med3);
        stages::medianFilter(dl, 5, range, med5);  // with invalid pixels inside windows
        UMat udl = dl.getUMat(ACCESS_READ), udr = dr.getUMat(ACCESS_READ), ulab, ufilled, umed3,
             umed5;
        stages::lrCheck(udl, udr, range, maxDiff, ulab);
        stages::fillInvalid(udl, ulab, range, ufilled);
        stages::medianFilter(ufilled, 3, range, umed3);
        stages::medianFilter(udl, 5, range, umed5);
        EXPECT_EQ(dttest::maxAbsDiff(lab, ulab.getMat(ACCESS_READ)), 0) << c;
        EXPECT_EQ(dttest::maxAbsDiff(filled, ufilled.getMat(ACCESS_READ)), 0) << c;
        EXPECT_EQ(dttest::maxAbsDiff(med3, umed3.getMat(ACCESS_READ)), 0) << c;
        EXPECT_EQ(dttest::maxAbsDiff(med5, umed5.getMat(ACCESS_READ)), 0) << c;
        EXPECT_GT(countNonZero(lab == stages::LABEL_CORRECT), 0) << c;

        for (int type : { CV_16S, CV_32F })
        {
            Mat out(c.size, type), big(c.size.height + 4, c.size.width + 6, type, Scalar(77));
            stages::toOutput(med3, range, out);
            UMat ubig = big.getUMat(ACCESS_RW).clone();
            UMat uout = ubig(Rect(3, 2, c.size.width, c.size.height));  // ROI output
            stages::toOutput(umed3, range, uout);
            Mat back = ubig.getMat(ACCESS_READ);
            EXPECT_EQ(dttest::maxAbsDiff(out, back(Rect(3, 2, c.size.width, c.size.height))), 0)
                << c;
            EXPECT_EQ(back.at<short>(0, 0) * 0 +
                          (type == CV_16S ? back.at<short>(0, 0) : int(back.at<float>(0, 0))),
                      77);
        }
    }
}

// The weighted median of the filled pixels: on the piecewise-constant maps (windows of a few
// values) and on maps of independent random values over the whole range (windows wider than the
// 64 bins: the power-of-two bin widths), with invalid pixels, random labels, the case's image
// (1 or 3 channels, a view into a larger image for the ROI cases).
TEST_P(LrCheckStage, WeightedMedianFillMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    Mat storage;
    const Mat image = dttest::caseImage(c, 43, storage);
    RNG rng(44);
    Mat noisy(c.size, CV_32F), labels(c.size, CV_8UC1);
    rng.fill(noisy, RNG::UNIFORM, float(c.minDisparity) - 1.0f,
             float(c.minDisparity + c.numDisparities - 1));
    rng.fill(labels, RNG::UNIFORM, 0, 8);  // a quarter mismatch (1) or occlusion (2)
    labels.setTo(stages::LABEL_CORRECT, labels > 2);
    for (const Mat& d : { randomDisparity(c.size, range, 45), noisy })
    {
        Mat out;
        stages::weightedMedianFill(d, labels, image, range, out);
        UMat uout;
        stages::weightedMedianFill(d.getUMat(ACCESS_READ), labels.getUMat(ACCESS_READ),
                                   image.getUMat(ACCESS_READ), range, uout);
        EXPECT_EQ(dttest::maxAbsDiff(out, uout.getMat(ACCESS_READ)), 0) << c;
        const Mat correct = labels == stages::LABEL_CORRECT;
        EXPECT_EQ(dttest::maxAbsDiff(out.setTo(0, ~correct), d.clone().setTo(0, ~correct)), 0)
            << c;  // the correct pixels are kept
        if (c.size.area() > 10000) EXPECT_GT(countNonZero((out != d) & ~correct), 1000) << c;
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, LrCheckStage, ::testing::ValuesIn(dttest::stageCases()));

using LrCheckOcl = dttest::OclStageTest;

// The weighted median at every pixel width of its kernel (OPENCV_DT_FUSED_TUNING pixvec): the
// one-pixel path GPUs run (1), a width that loops over its pixels (4) and the CPUs' vector paths
// (8, 16), on 1- and 3-channel images, one a view, windows that cross every edge.
TEST_F(LrCheckOcl, WeightedMedianFillEveryPixelWidthMatchesReference)
{
    const stages::DisparityRange range{ -3, 40 };
    const Size size(203, 57);  // 203 = 25 * 8 + 3: full groups and a ragged end
    const Mat d = randomDisparity(size, range, 46);
    Mat labels(size, CV_8UC1);
    RNG(47).fill(labels, RNG::UNIFORM, 0, 6);
    labels.setTo(stages::LABEL_CORRECT, labels > 2);
    for (const dttest::StageCase& c :
         { dttest::StageCase{ size, 0, 1, 1, false }, dttest::StageCase{ size, 0, 1, 3, true } })
    {
        Mat storage, ref;
        const Mat image = dttest::caseImage(c, 48, storage);
        stages::weightedMedianFill(d, labels, image, range, ref);
        for (const char* width : { "pixvec=1", "pixvec=4", "pixvec=8", "pixvec=16" })
        {
            ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", width, 1), 0);
            UMat out;
            stages::weightedMedianFill(d.getUMat(ACCESS_READ), labels.getUMat(ACCESS_READ),
                                       image.getUMat(ACCESS_READ), range, out);
            ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
            EXPECT_EQ(dttest::maxAbsDiff(ref, out.getMat(ACCESS_READ)), 0)
                << width << ", " << c.channels << " channels";
        }
        EXPECT_GT(countNonZero(ref != d), 2000);  // the test smooths many pixels
    }
}

TEST_F(LrCheckOcl, DegenerateSizesAndTolerancesMatchReference)
{
    // Single rows and columns, tiny maps (the fill's scans cover rows + cols - 1 diagonals in
    // groups of 16 lines; lr_hits marks from every right pixel), tolerance 0 and a wide one,
    // noisy maps so that all three labels occur.
    for (Size sz : { Size(1, 1), Size(7, 1), Size(1, 9), Size(2, 3), Size(17, 19), Size(33, 2) })
        for (float maxDiff : { 0.0f, 1.0f, 40.0f })
            for (int minDisp : { -4, 0 })
            {
                stages::DisparityRange range{ minDisp, 9 };
                Mat dl(sz, CV_32F), dr(sz, CV_32F);
                RNG rng(uint64_t(sz.area() * 131 + int(maxDiff) * 7 + minDisp + 100));
                rng.fill(dl, RNG::UNIFORM, float(minDisp) - 1.0f, float(minDisp + 9));
                rng.fill(dr, RNG::UNIFORM, float(minDisp) - 1.0f, float(minDisp + 9));
                Mat lab, filled, ulab, ufilled;
                stages::lrCheck(dl, dr, range, maxDiff, lab);
                stages::fillInvalid(dl, lab, range, filled);
                UMat udl = dl.getUMat(ACCESS_READ), udr = dr.getUMat(ACCESS_READ), ul, uf;
                stages::lrCheck(udl, udr, range, maxDiff, ul);
                stages::fillInvalid(udl, ul, range, uf);
                EXPECT_EQ(dttest::maxAbsDiff(lab, ul.getMat(ACCESS_READ)), 0)
                    << sz << " " << maxDiff << " " << minDisp;
                EXPECT_EQ(dttest::maxAbsDiff(filled, uf.getMat(ACCESS_READ)), 0)
                    << sz << " " << maxDiff << " " << minDisp;
                if (sz == Size(17, 19) && maxDiff == 1.0f)  // the case exercises every label
                    for (int l :
                         { stages::LABEL_CORRECT, stages::LABEL_MISMATCH, stages::LABEL_OCCLUSION })
                        EXPECT_GT(countNonZero(lab == l), 0) << "label " << l << " min " << minDisp;
            }
}

TEST(LrCheckReference, LabelsAndFillRules)
{
    // One row, range 0..3. Left map: x=4 has d=2 and the right map agrees at x-2=2 -> correct.
    stages::DisparityRange range{ 0, 4 };
    Mat dl(1, 8, CV_32F, Scalar(0.0f)), dr(1, 8, CV_32F, Scalar(3.0f));
    dl.at<float>(0, 4) = 2.0f;
    dr.at<float>(0, 2) = 2.0f;
    dl.at<float>(0, 5) = 1.0f;  // right at 4 says 3 -> not consistent; d=3 consistent (dr(2)=2? no)
    Mat lab;
    stages::lrCheck(dl, dr, range, 0.0f, lab);
    EXPECT_EQ(lab.at<uchar>(0, 4), stages::LABEL_CORRECT);
    // x=5: d=1 -> dr(4)=3 mismatch; other d: d=3 -> dr(2)=2 no; d=2 -> dr(3)=3 no; d=0 -> dr(5)=3 no
    EXPECT_EQ(lab.at<uchar>(0, 5), stages::LABEL_OCCLUSION);
    // x=6, dl=0: dr(6)=3 no; d=3 -> dr(3)=3 yes -> mismatch
    EXPECT_EQ(lab.at<uchar>(0, 6), stages::LABEL_MISMATCH);

    // Fill: an occluded pixel takes the nearest correct pixel on its left.
    Mat d(1, 6, CV_32F, Scalar(9.0f)), labels(1, 6, CV_8UC1, Scalar(stages::LABEL_CORRECT)), out;
    d.at<float>(0, 1) = 1.0f;
    d.at<float>(0, 4) = 4.0f;
    labels.at<uchar>(0, 2) = stages::LABEL_OCCLUSION;
    labels.at<uchar>(0, 3) = stages::LABEL_OCCLUSION;
    labels.at<uchar>(0, 0) = stages::LABEL_OCCLUSION;  // nothing on the left: nearest on the right
    stages::fillInvalid(d, labels, range, out);
    EXPECT_EQ(out.at<float>(0, 2), 1.0f);
    EXPECT_EQ(out.at<float>(0, 3), 1.0f);
    EXPECT_EQ(out.at<float>(0, 0), 1.0f);

    // A row without any correct pixel: nothing to interpolate from, every pixel keeps its value.
    Mat lonely(1, 5, CV_8UC1, Scalar(stages::LABEL_OCCLUSION));
    Mat d1 = d.colRange(0, 5).clone(), out1;
    stages::fillInvalid(d1, lonely, range, out1);
    EXPECT_EQ(dttest::maxAbsDiff(out1, d1), 0);

    // A mismatched pixel takes the lower median of the nearest correct pixels in 16 directions.
    Mat d2(5, 5, CV_32F), l2(5, 5, CV_8UC1, Scalar(stages::LABEL_CORRECT)), out2;
    for (int i = 0; i < 25; ++i) d2.at<float>(i / 5, i % 5) = float(i);
    l2.at<uchar>(2, 2) = stages::LABEL_MISMATCH;
    stages::fillInvalid(d2, l2, range, out2);
    // Neighbours found at distance 1 in 16 directions (rounded): values 11..13, 7, 17, 6, 8, 16, 18
    // with repeats; the lower median of {13,13,12? ...} is computed here independently:
    std::vector<float> found;
    const double pi = 3.14159265358979;
    for (int i = 0; i < 16; ++i)
    {
        int xx = 2 + int(std::rint(float(std::cos(i * pi / 8)))),
            yy = 2 + int(std::rint(float(std::sin(i * pi / 8))));
        found.push_back(d2.at<float>(yy, xx));
    }
    std::sort(found.begin(), found.end());
    EXPECT_EQ(out2.at<float>(2, 2), found[7]);
}

TEST(LrCheckReference, LeftEdgeFillRule)
{
    // (x=0, y=1) has nothing correct on its left: it takes its right neighbour (2), or the
    // smaller of the down-right and up-right neighbours when that is nearer (larger).
    const stages::DisparityRange range{ 0, 16 };
    Mat d = (Mat_<float>(3, 3) << 9, 6, 9, 0, 2, 9, 9, 5, 9), out;
    Mat labels(3, 3, CV_8UC1, Scalar(stages::LABEL_CORRECT));
    for (uchar l : { uchar(stages::LABEL_OCCLUSION), uchar(stages::LABEL_MISMATCH) })
    {
        labels.at<uchar>(1, 0) = l;
        stages::fillInvalid(d, labels, range, out);
        EXPECT_EQ(out.at<float>(1, 0), 5.0f) << int(l);  // both diagonals see the nearer surface
    }
    d.at<float>(0, 1) = 1.0f;  // only one diagonal is nearer (a slanted ground): the right one
    stages::fillInvalid(d, labels, range, out);
    EXPECT_EQ(out.at<float>(1, 0), 2.0f);
    labels.at<uchar>(1, 1) = stages::LABEL_OCCLUSION;  // nothing on the row: the diagonals
    labels.at<uchar>(1, 2) = stages::LABEL_OCCLUSION;
    stages::fillInvalid(d, labels, range, out);
    EXPECT_EQ(out.at<float>(1, 0), 1.0f);
    labels.at<uchar>(1, 0) = stages::LABEL_CORRECT;  // a correct pixel on the left: MC-CNN's rule
    stages::fillInvalid(d, labels, range, out);
    EXPECT_EQ(out.at<float>(1, 1), 0.0f);
}

// The weighted median's colour weight (a polynomial, so that the kernel's vector path and the
// reference's table agree bit for bit) is exp(-m / 10) to within 1e-5 and decreases with m.
TEST(LrCheckReference, WeightedMedianColourWeightIsTheExponential)
{
    for (int m = 0; m < 256; ++m)
    {
        const double w = stages::wmfColourWeight(m), e = std::exp(-m / 10.0);
        EXPECT_NEAR(w / e, 1.0, 1e-5) << m;
        if (m > 0) EXPECT_LT(w, stages::wmfColourWeight(m - 1)) << m;
    }
}

// The weighted median's rules on small maps: a streak of the background's value across an object
// of another colour takes the object's disparity, a window of one value gives that value exactly,
// values below the range weigh nothing, the correct pixels stay, and a bad image is an error.
TEST(LrCheckReference, WeightedMedianFillRules)
{
    const stages::DisparityRange range{ 0, 64 };
    // Left 20 columns grey 50 at d = 10, right 21 columns grey 200 at d = 30; the fill gave the
    // background's 10 to the object's first two columns 20, 21 (not correct).
    Mat img(15, 41, CV_8UC1, Scalar(50)), d(15, 41, CV_32F, Scalar(10.0f));
    Mat labels(15, 41, CV_8UC1, Scalar(stages::LABEL_CORRECT)), out;
    img.colRange(20, 41).setTo(200);
    d.colRange(22, 41).setTo(30.0f);
    labels.colRange(20, 22).setTo(stages::LABEL_OCCLUSION);
    stages::weightedMedianFill(d, labels, img, range, out);
    for (int y = 0; y < 15; ++y)
        for (int x = 20; x < 22; ++x)
        {
            EXPECT_GE(out.at<float>(y, x), 29.5f) << x << "," << y;
            EXPECT_LE(out.at<float>(y, x), 30.0f) << x << "," << y;
        }
    EXPECT_EQ(dttest::maxAbsDiff(out.colRange(0, 20), d.colRange(0, 20)), 0);
    EXPECT_EQ(dttest::maxAbsDiff(out.colRange(22, 41), d.colRange(22, 41)), 0);
    // One value in the window, with a pixel without disparity: that value, exactly.
    Mat flat(21, 21, CV_32F, Scalar(17.25f));
    Mat mixed(21, 21, CV_8UC1, Scalar(stages::LABEL_MISMATCH));
    flat.at<float>(10, 10) = range.invalid();
    stages::weightedMedianFill(flat, mixed, Mat(21, 21, CV_8UC3, Scalar(1, 2, 3)), range, out);
    EXPECT_EQ(countNonZero(out != 17.25f), 0);
    // Nothing valid in the window: the pixel keeps its value.
    Mat none(3, 3, CV_32F, Scalar(range.invalid()));
    stages::weightedMedianFill(none, mixed(Rect(0, 0, 3, 3)), Mat(3, 3, CV_8UC1, Scalar(0)), range,
                               out);
    EXPECT_EQ(countNonZero(out != range.invalid()), 0);
    try
    {
        stages::weightedMedianFill(d, labels, img.colRange(0, 40), range, out);
        ADD_FAILURE() << "an image of another size accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("expected an 8UC1 or 8UC3 image of the disparity's size"),
                  std::string::npos)
            << e.msg;
    }
    EXPECT_THROW(stages::weightedMedianFill(d, labels, Mat(15, 41, CV_16UC1), range, out),
                 cv::Exception);
}

// A row whose left columns have nothing correct: its surface continued along the least-squares
// line through the next 24 correct pixels (exact here: values in 1/8 steps), unless a pixel of
// those 24 is not correct, the row is too short or the line is steeper than 0.25 px per px;
// clamped to the range.
TEST(LrCheckReference, LeftEdgeLineRule)
{
    const int w = 40, first = 6;  // x < first: occluded
    auto row = [&](float at6, float slope) {
        Mat d(1, w, CV_32F);
        for (int x = 0; x < w; ++x) d.at<float>(0, x) = at6 + slope * float(x - first);
        return d;
    };
    Mat labels(1, w, CV_8UC1, Scalar(stages::LABEL_CORRECT)), out;
    labels.colRange(0, first).setTo(stages::LABEL_OCCLUSION);
    const stages::DisparityRange range{ 0, 64 };
    stages::fillInvalid(row(27.25f, -0.125f), labels, range, out);
    for (int x = 0; x < first; ++x) EXPECT_EQ(out.at<float>(0, x), 28.0f - 0.125f * x) << x;
    stages::fillInvalid(row(27.25f, -0.375f), labels, range, out);  // too steep: a depth edge
    for (int x = 0; x < first; ++x) EXPECT_EQ(out.at<float>(0, x), 27.25f) << x;
    stages::fillInvalid(row(30.0f, 0.25f).colRange(0, 29), labels.colRange(0, 29), range, out);
    EXPECT_EQ(out.at<float>(0, 0), 30.0f);  // 23 correct pixels only: the nearest one
    Mat gap = labels.clone();
    gap.at<uchar>(0, first + 23) = stages::LABEL_MISMATCH;
    stages::fillInvalid(row(30.0f, 0.25f), gap, range, out);
    EXPECT_EQ(out.at<float>(0, 0), 30.0f);
    stages::fillInvalid(row(30.0f, -0.25f), labels, stages::DisparityRange{ 0, 32 }, out);
    EXPECT_EQ(out.at<float>(0, 2), 31.0f);
    EXPECT_EQ(out.at<float>(0, 0), 31.0f);  // 31.5 beyond the range's last disparity 31
    stages::fillInvalid(row(1.0f, 0.25f), labels, stages::DisparityRange{ 0, 32 }, out);
    EXPECT_EQ(out.at<float>(0, 0), 0.0f);  // -0.5 below the range
}

// The left edge's line on the device: slanted rows (slopes on both sides of the limit), left
// runs without a correct pixel of random widths, scattered failures, odd sizes; bitwise equal.
TEST_F(LrCheckOcl, LeftEdgeLineMatchesReference)
{
    for (Size sz : { Size(23, 5), Size(61, 7), Size(97, 13), Size(200, 9) })
    {
        RNG rng(uint64_t(sz.area()));
        const stages::DisparityRange range{ -3, 40 };
        Mat d(sz, CV_32F), labels(sz, CV_8UC1, Scalar(stages::LABEL_CORRECT));
        for (int y = 0; y < sz.height; ++y)
        {
            const float slope = rng.uniform(-0.4f, 0.4f), at0 = rng.uniform(5.0f, 30.0f);
            for (int x = 0; x < sz.width; ++x)
                d.at<float>(y, x) = at0 + slope * float(x) + rng.uniform(-0.3f, 0.3f);
            labels.row(y).colRange(0, rng.uniform(0, sz.width / 3)).setTo(stages::LABEL_OCCLUSION);
            for (int k = 0; k < sz.width / 20; ++k)
                labels.at<uchar>(y, rng.uniform(0, sz.width)) = stages::LABEL_MISMATCH;
        }
        Mat out, plain;
        stages::fillInvalid(d, labels, range, out);
        UMat uout;
        stages::fillInvalid(d.getUMat(ACCESS_READ), labels.getUMat(ACCESS_READ), range, uout);
        EXPECT_EQ(dttest::maxAbsDiff(out, uout.getMat(ACCESS_READ)), 0) << sz;
        // some left-edge pixels took the line, not the nearest correct pixel's value
        int continued = 0;
        for (int y = 0; y < sz.height; ++y)
        {
            const uchar* lab = labels.ptr<uchar>(y);
            const int xr = int(std::find(lab, lab + sz.width, uchar(stages::LABEL_CORRECT)) - lab);
            for (int x = 0; x < xr; ++x) continued += out.at<float>(y, x) != d.at<float>(y, xr);
        }
        if (sz.width >= 61) EXPECT_GT(continued, 0) << sz;
    }
}

namespace {

// A disparity map, labels and an image with the structure refineOcclusions looks for: steps of
// the disparity every few columns, runs of every label, colour edges every 6 columns (the image
// of the case, its columns repeated in blocks, possibly a ROI).
struct OcclusionCase
{
    Mat disp, labels, image, storage;
};

OcclusionCase occlusionCase(const StageCase& c, uint64_t seed)
{
    OcclusionCase o;
    RNG rng(seed);
    stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    o.disp = randomDisparity(c.size, range, seed);
    o.labels.create(c.size, CV_8UC1);
    for (int y = 0; y < c.size.height; ++y)
        for (int x = 0; x < c.size.width;)
        {
            const int run = rng.uniform(1, 9), l = rng.uniform(0, 5);  // correct 3 times in 5
            for (int k = x; k < std::min(x + run, c.size.width); ++k)
                o.labels.at<uchar>(y, k) = uchar(l < 3 ? stages::LABEL_CORRECT : l - 2);
            x += run;
        }
    Mat noise = dttest::caseImage(c, seed + 1, o.storage);
    for (int y = 0; y < c.size.height; ++y)
        for (int x = c.size.width - 1; x >= 0; --x)
            for (int ch = 0; ch < c.channels; ++ch)
                noise.ptr<uchar>(y)[x * c.channels + ch] =
                    noise.ptr<uchar>(y)[(x / 6) * c.channels + ch];
    o.image = noise;
    return o;
}

int widened(const Mat& before, const Mat& after)
{
    return countNonZero((before == stages::LABEL_CORRECT) & (after == stages::LABEL_OCCLUSION));
}

}  // namespace

TEST_P(LrCheckStage, RefineOcclusionsMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    const OcclusionCase o = occlusionCase(c, 77 + uint64_t(c.size.area()));
    Mat out;
    stages::refineOcclusions(o.disp, o.image, o.labels, out);
    UMat uout;
    stages::refineOcclusions(o.disp.getUMat(ACCESS_READ), o.image.getUMat(ACCESS_READ),
                             o.labels.getUMat(ACCESS_READ), uout);
    EXPECT_EQ(dttest::maxAbsDiff(out, uout.getMat(ACCESS_READ)), 0) << c;
    // only ever more occlusions: a correct pixel stays or becomes an occlusion, a mismatch too
    EXPECT_EQ(
        countNonZero((o.labels == stages::LABEL_OCCLUSION) & (out != stages::LABEL_OCCLUSION)), 0)
        << c;
    EXPECT_EQ(countNonZero((out == stages::LABEL_MISMATCH) & (o.labels != stages::LABEL_MISMATCH)),
              0)
        << c;
    if (c.size.area() > 10000) EXPECT_GT(widened(o.labels, out), 0) << c;
}

TEST_F(LrCheckOcl, RefineOcclusionsMatchesReferenceOnTeddy)
{
    // Teddy's GT fattened like a window aggregation does (a 1x9 max filter), its right view by
    // forward warping (the nearest disparity wins), checked: occlusions beside foreground edges
    // that the real left image tells apart.
    const dttest::Scene s = dttest::loadScene("middlebury2003", "teddy");
    stages::DisparityRange range{ 0, s.ndisp };
    Mat dl;
    dilate(s.gt, dl, getStructuringElement(MORPH_RECT, Size(9, 1)));
    Mat dr(dl.size(), CV_32F, Scalar(range.invalid()));
    for (int y = 0; y < dl.rows; ++y)
        for (int x = 0; x < dl.cols; ++x)
        {
            const float d = dl.at<float>(y, x);
            const int xr = x - int(std::lround(d));
            if (d > 0 && xr >= 0 && d > dr.at<float>(y, xr)) dr.at<float>(y, xr) = d;
        }
    Mat lab, out;
    stages::lrCheck(dl, dr, range, 1.0f, lab);
    stages::refineOcclusions(dl, s.left, lab, out);
    UMat uout;
    stages::refineOcclusions(dl.getUMat(ACCESS_READ), s.left.getUMat(ACCESS_READ),
                             lab.getUMat(ACCESS_READ), uout);
    EXPECT_EQ(dttest::maxAbsDiff(out, uout.getMat(ACCESS_READ)), 0);
    EXPECT_GT(widened(lab, out), 500);
    // the fill of those labels, the left edge's columns x < d included
    Mat filled;
    UMat ufilled;
    stages::fillInvalid(dl, out, range, filled);
    stages::fillInvalid(dl.getUMat(ACCESS_READ), uout, range, ufilled);
    EXPECT_EQ(dttest::maxAbsDiff(filled, ufilled.getMat(ACCESS_READ)), 0);
    // and their weighted median on the real image
    Mat smoothed;
    UMat usmoothed;
    stages::weightedMedianFill(filled, out, s.left, range, smoothed);
    stages::weightedMedianFill(ufilled, uout, s.left.getUMat(ACCESS_READ), range, usmoothed);
    EXPECT_EQ(dttest::maxAbsDiff(smoothed, usmoothed.getMat(ACCESS_READ)), 0);
    EXPECT_GT(countNonZero(smoothed != filled), 1000);
}

TEST(LrCheckReference, RefineOcclusionsRules)
{
    // One row: background d = 2 up to x = 4, an occlusion at 5..6, the foreground d = 9 from 7
    // whose first pixels 7..9 still have the background's colour (fattened); the colour edge at 10.
    Mat d(1, 16, CV_32F, Scalar(9.0f)), lab(1, 16, CV_8UC1, Scalar(stages::LABEL_CORRECT));
    Mat img(1, 16, CV_8UC1, Scalar(200));
    for (int x = 0; x < 5; ++x) d.at<float>(0, x) = 2.0f;
    for (int x = 0; x < 10; ++x) img.at<uchar>(0, x) = 50;
    lab.at<uchar>(0, 5) = stages::LABEL_OCCLUSION;
    lab.at<uchar>(0, 6) = stages::LABEL_MISMATCH;
    Mat out;
    stages::refineOcclusions(d, img, lab, out);
    for (int x = 0; x < 16; ++x)
        EXPECT_EQ(int(out.at<uchar>(0, x)),
                  x >= 5 && x < 10 ? int(stages::LABEL_OCCLUSION) : int(stages::LABEL_CORRECT))
            << x;
    // The same row 32 pixels long, its colour edge past the disparity step: within the step and
    // the margin for the aggregation's fattening (7 + ceil(9 - 2) + 8 = 22) it is the widening's
    // end; beyond (23), nothing widened, the run (it holds an occlusion) all occlusion.
    Mat dLong(1, 32, CV_32F, Scalar(9.0f)), labLong(1, 32, CV_8UC1, Scalar(stages::LABEL_CORRECT));
    dLong.colRange(0, 5).setTo(Scalar(2.0f));
    lab.colRange(0, 16).copyTo(labLong.colRange(0, 16));
    for (const int edge : { 22, 23 })
    {
        Mat imgLong(1, 32, CV_8UC1, Scalar(50));
        imgLong.colRange(edge, 32).setTo(Scalar(200));
        stages::refineOcclusions(dLong, imgLong, labLong, out);
        EXPECT_EQ(widened(labLong, out), edge == 22 ? 22 - 7 : 0) << edge;
        EXPECT_EQ(int(out.at<uchar>(0, 6)), int(stages::LABEL_OCCLUSION)) << edge;
    }
    // A texture edge inside the fattened band (12 -> 60 at 8, both far from the foreground's 200):
    // the widening goes on to the object's edge at 10, the last edge up to which every pixel is
    // nearer the background's colour (12 at x = 4) than the edge's.
    img.setTo(Scalar(200));
    img.colRange(0, 8).setTo(Scalar(12));
    img.colRange(8, 10).setTo(Scalar(60));
    stages::refineOcclusions(d, img, lab, out);
    EXPECT_EQ(widened(lab, out), 3);  // 7, 8, 9
    EXPECT_EQ(int(out.at<uchar>(0, 10)), int(stages::LABEL_CORRECT));
    // ... but not past an edge where a pixel before it is nearer the edge's colour (60 at 8..9
    // against 200 from 10, the background 12: 60 is nearer 12 than 200, so that edge is taken;
    // with 160 at 8..9, they are nearer 200 and the widening stops at the texture edge at 8).
    img.colRange(8, 10).setTo(Scalar(160));
    stages::refineOcclusions(d, img, lab, out);
    EXPECT_EQ(widened(lab, out), 1);  // 7
    // Islands: correct runs shorter than 6 pixels beside an occlusion, of the colour on both
    // sides, become occlusion (the fill would take their foreground value for the background);
    // one of a colour of its own (a pole) stays, and so does a run of 6.
    {
        Mat flat(1, 16, CV_32F, Scalar(2.0f)),
            islands(1, 16, CV_8UC1, Scalar(stages::LABEL_CORRECT));
        for (const int x : { 2, 3, 5, 6, 13 }) islands.at<uchar>(0, x) = stages::LABEL_OCCLUSION;
        Mat grey(1, 16, CV_8UC1, Scalar(50));
        stages::refineOcclusions(flat, grey, islands, out);
        EXPECT_EQ(int(out.at<uchar>(0, 4)), int(stages::LABEL_OCCLUSION));  // island of 1
        for (const int x : { 0, 1, 7, 8, 9, 10, 11, 12, 14, 15 })  // edge runs, the run of 6
            EXPECT_EQ(int(out.at<uchar>(0, x)), int(stages::LABEL_CORRECT)) << x;
        grey.at<uchar>(0, 4) = 80;  // 30 from both sides: a pole
        stages::refineOcclusions(flat, grey, islands, out);
        EXPECT_EQ(int(out.at<uchar>(0, 4)), int(stages::LABEL_CORRECT));
        islands.at<uchar>(0, 13) = stages::LABEL_MISMATCH;  // the run 7..12 of 6 beside mismatches
        islands.at<uchar>(0, 6) = stages::LABEL_MISMATCH;
        islands.at<uchar>(0, 5) = stages::LABEL_MISMATCH;
        grey.at<uchar>(0, 4) = 50;
        stages::refineOcclusions(flat, grey, islands, out);
        EXPECT_EQ(int(out.at<uchar>(0, 4)), int(stages::LABEL_OCCLUSION));  // occlusion on its left
        EXPECT_EQ(int(out.at<uchar>(0, 10)), int(stages::LABEL_CORRECT));
    }
    // A foreground on the left (a step down): no occlusion of the left view, nothing widened;
    // a run of mismatches alone stays as it is.
    Mat flipped, lab2(1, 16, CV_8UC1, Scalar(stages::LABEL_CORRECT));
    flip(d, flipped, 1);  // 9 up to x = 8, 2 from 11
    lab2.at<uchar>(0, 9) = stages::LABEL_MISMATCH;
    lab2.at<uchar>(0, 10) = stages::LABEL_MISMATCH;
    for (int x = 0; x < 16; ++x) img.at<uchar>(0, x) = x < 12 ? 50 : 200;
    stages::refineOcclusions(flipped, img, lab2, out);
    EXPECT_EQ(dttest::maxAbsDiff(out, lab2), 0);
    // An image of another size is refused with a message.
    EXPECT_THROW(stages::refineOcclusions(d, Mat(1, 15, CV_8UC1), lab, out), cv::Exception);
}
