// SPDX-License-Identifier: Apache-2.0
// The -i/-e rectification: raw views made from a rectified pair through a known distorted,
// rotated rig come back to the rectified pair.
#include "sample_test_util.hpp"
#include "stereo_rectifier.hpp"
#include "test_common.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace {

const cv::Size kSize(160, 120);

/** A rig like OpenCV's stereo_calib output: distortion, a slight rotation, 60 mm apart. */
cv::dt::sample::OpenCVRectification testRig()
{
    cv::dt::sample::OpenCVRectification r;
    r.m1 = (cv::Mat_<double>(3, 3) << 150, 0, 81, 0, 151, 58, 0, 0, 1);
    r.m2 = (cv::Mat_<double>(3, 3) << 152, 0, 78, 0, 150, 62, 0, 0, 1);
    r.d1 = (cv::Mat_<double>(1, 5) << -0.12, 0.02, 0.001, -0.001, 0);
    r.d2 = (cv::Mat_<double>(1, 5) << -0.10, 0.015, -0.001, 0.0005, 0);
    cv::Mat rotation, q;
    cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), rotation);
    const cv::Mat t = (cv::Mat_<double>(3, 1) << -60, 1, 0.5);
    cv::stereoRectify(r.m1, r.d1, r.m2, r.d2, kSize, rotation, t, r.r1, r.r2, r.p1, r.p2, q,
                      cv::CALIB_ZERO_DISPARITY, 0);
    return r;
}

/** The raw view whose rectification is `rectified`: each raw pixel looks up its rectified
position, undistortPoints(pixel, M, D, R, P). */
cv::Mat rawView(const cv::Mat& rectified, const cv::Mat& m, const cv::Mat& d, const cv::Mat& r,
                const cv::Mat& p)
{
    std::vector<cv::Point2f> pixels, positions;
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x) pixels.emplace_back(float(x), float(y));
    cv::undistortPoints(pixels, positions, m, d, r, p);
    cv::Mat map(kSize, CV_32FC2, positions.data()), raw;
    cv::remap(rectified, raw, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return raw;
}

double centralMeanAbsDiff(const cv::Mat& a, const cv::Mat& b)
{
    const cv::Rect centre(kSize.width / 5, kSize.height / 5, 3 * kSize.width / 5,
                          3 * kSize.height / 5);
    return cv::norm(a(centre), b(centre), cv::NORM_L1) / (centre.area() * a.channels());
}

}  // namespace

TEST(SampleRectifier, RawViewsOfAKnownRigComeBackRectified)
{
    cv::Mat left, right;
    dttest::shiftedPair(kSize, CV_8UC3, 6, 7, left, right);
    cv::GaussianBlur(left, left, cv::Size(), 2.0);  // smooth: two resamplings stay close
    cv::GaussianBlur(right, right, cv::Size(), 2.0);
    const cv::dt::sample::OpenCVRectification rig = testRig();
    const cv::Mat rawLeft = rawView(left, rig.m1, rig.d1, rig.r1, rig.p1);
    const cv::Mat rawRight = rawView(right, rig.m2, rig.d2, rig.r2, rig.p2);
    // The raw views really are displaced (else the test would prove nothing).
    EXPECT_GT(centralMeanAbsDiff(rawLeft, left), 5.0);
    EXPECT_GT(centralMeanAbsDiff(rawRight, right), 5.0);

    cv::dt::sample::StereoRectifier rectifier(rig);
    cv::Mat rectLeft, rectRight;
    for (int run = 0; run < 2; ++run)  // the second run reuses the maps
    {
        rectifier.rectify(rawLeft, rawRight, rectLeft, rectRight);
        ASSERT_EQ(rectLeft.size(), kSize);
        // Bilinear twice (fixed-point maps) on a blurred texture: within 1.5 grey levels.
        EXPECT_LT(centralMeanAbsDiff(rectLeft, left), 1.5) << centralMeanAbsDiff(rectLeft, left);
        EXPECT_LT(centralMeanAbsDiff(rectRight, right), 1.5);
    }
    EXPECT_THROW(rectifier.rectify(rawLeft, rawRight.colRange(0, 100), rectLeft, rectRight),
                 cv::Exception);
}
