// SPDX-License-Identifier: Apache-2.0
// Stage 1 (grayscale, census, cost volume): OpenCL against the C++ reference, plus properties.
#include "stage_cases.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

#include <opencv2/imgproc.hpp>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

class CostVolumeStage : public dttest::OclStageTest, public ::testing::WithParamInterface<StageCase>
{};

TEST_P(CostVolumeStage, OpenCLMatchesReferenceExactly)
{
    const StageCase c = GetParam();
    Mat sl, sr;
    Mat left = dttest::caseImage(c, 1, sl), right = dttest::caseImage(c, 2, sr);
    stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    for (int window : { 3, 7 })
    {
        Mat gl, gr, cl, cr, vol;
        stages::grayscale(left, gl);
        stages::grayscale(right, gr);
        stages::census(gl, window, cl);
        stages::census(gr, window, cr);
        stages::costVolume(left, right, cl, cr, window, range, 0.43f, vol);

        UMat ul = left.getUMat(ACCESS_READ), ur = right.getUMat(ACCESS_READ);
        UMat ugl, ugr, ucl, ucr, uvol;
        stages::grayscale(ul, ugl);
        stages::grayscale(ur, ugr);
        stages::census(ugl, window, ucl);
        stages::census(ugr, window, ucr);
        stages::costVolume(ul, ur, ucl, ucr, window, range, 0.43f, uvol);

        EXPECT_EQ(dttest::maxAbsDiff(gl, ugl.getMat(ACCESS_READ)), 0) << c;
        Mat a = cl.reshape(1), b = ucl.getMat(ACCESS_READ).reshape(1);
        EXPECT_EQ(cv::norm(a, b, NORM_INF), 0) << c << " census " << window;
        // Integer terms, the same float operations: identical values.
        EXPECT_EQ(dttest::maxAbsDiff(vol, uvol.getMat(ACCESS_READ)), 0)
            << c << " window " << window;
    }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, CostVolumeStage, ::testing::ValuesIn(dttest::stageCases()));

class CostVolumeWide : public dttest::OclStageTest
{};

TEST_F(CostVolumeWide, RangesWiderThanTheImageReadOnlyItsPixels)
{
    // Slices with no match at all (|d| >= cols) read clamped pixels: the C++ reference and the
    // kernel agree on them too, and neither reads outside the rows (tall images: the census
    // buffers have their own pages, where a read before the first row faults).
    for (const Size size : { Size(5, 3), Size(7, 6000) })
    {
        Mat left = dttest::randomImage(size, CV_8UC3, 31),
            right = dttest::randomImage(size, CV_8UC3, 32);
        Mat gl, gr, cl, cr, vol;
        stages::grayscale(left, gl);
        stages::grayscale(right, gr);
        stages::census(gl, 7, cl);
        stages::census(gr, 7, cr);
        const stages::DisparityRange range{ -9, 64 };
        stages::costVolume(left, right, cl, cr, 7, range, 0.43f, vol);
        UMat uvol;
        stages::costVolume(left.getUMat(ACCESS_READ), right.getUMat(ACCESS_READ),
                           cl.getUMat(ACCESS_READ), cr.getUMat(ACCESS_READ), 7, range, 0.43f, uvol);
        EXPECT_EQ(dttest::maxAbsDiff(vol, uvol.getMat(ACCESS_READ)), 0) << size;
        // d = 54 (k = 63) at x = 0: left column 4 against right column 0
        Mat one;
        stages::costVolume(left.colRange(size.width - 1, size.width), right.colRange(0, 1),
                           cl.colRange(size.width - 1, size.width).clone(),
                           cr.colRange(0, 1).clone(), 7, stages::DisparityRange{ 0, 1 }, 0.43f,
                           one);
        EXPECT_EQ(vol.at<float>(0, 63), one.at<float>(0, 0)) << size;
    }
}

TEST(CostVolumeReference, GrayscaleMatchesOpenCV)
{
    Mat img = dttest::randomImage(Size(41, 17), CV_8UC3, 7), gray, cvGray;
    stages::grayscale(img, gray);
    cvtColor(img, cvGray, COLOR_BGR2GRAY);
    EXPECT_LE(dttest::maxAbsDiff(gray, cvGray), 1);  // OpenCV may use a SIMD path that rounds alike
}

TEST(CostVolumeReference, CensusBitsAndBorder)
{
    // A single bright pixel in a dark image: the centre's descriptor is all ones (every neighbour
    // darker) and a neighbour's descriptor has no bit set (nothing darker than 0).
    Mat gray = Mat::zeros(9, 9, CV_8UC1), bits;
    gray.at<uchar>(4, 4) = 200;
    stages::census(gray, 7, bits);
    EXPECT_EQ(bits.at<uint64_t>(4, 4), (uint64_t(1) << 48) - 1);
    EXPECT_EQ(bits.at<uint64_t>(4, 5), 0u);
    // Corners of a ramp 10*(x+y): neighbours outside are read at the nearest border pixel.
    Mat ramp(5, 5, CV_8UC1);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x) ramp.at<uchar>(y, x) = uchar(10 * (x + y));
    stages::census(ramp, 3, bits);
    EXPECT_EQ(bits.at<uint64_t>(0, 0), 0u);
    // (4,4) = 80; window in row-major order, clamped: 60 70 70 / 70 . 80 / 70 80 80 -> 11110100
    EXPECT_EQ(bits.at<uint64_t>(4, 4), 0xF4u);
}

TEST(CostVolumeReference, NormalizedTermsAndOutOfImageColumns)
{
    Mat left, right;
    dttest::shiftedPair(Size(40, 6), CV_8UC3, 4, 3, left, right);
    Mat gl, gr, cl, cr, vol;
    stages::grayscale(left, gl);
    stages::grayscale(right, gr);
    stages::census(gl, 7, cl);
    stages::census(gr, 7, cr);
    stages::DisparityRange range{ 0, 10 };
    stages::costVolume(left, right, cl, cr, 7, range, 0.43f, vol);
    double lo, hi;
    minMaxLoc(vol, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
    // x - d < 0: the cell repeats the cost of column x = d (the first column whose match exists).
    for (int y = 0; y < 6; ++y)
        for (int d = 1; d < 10; ++d)
            for (int x = 0; x < d; ++x)
                EXPECT_EQ(vol.at<float>(y, x * 10 + d), vol.at<float>(y, d * 10 + d));
}
