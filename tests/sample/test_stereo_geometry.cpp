// SPDX-License-Identifier: Apache-2.0
// Reprojection, depth and PLY on a synthetic slanted plane whose disparity follows from a known
// calibration: the recovered points must lie on the plane, pixels without a disparity must be
// left out, and the PLY read back must hold exactly the valid points with the image's colours.
#include "sample_test_util.hpp"
#include "stereo_geometry.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>

using cv::dt::sample::StereoCalibration;
using sampletest::TempDir;

namespace {

/** f 500 px, principal point (40.5, 30.25), doffs 3 px, baseline 120 mm (given in mm). */
StereoCalibration testCalibration()
{
    StereoCalibration c;
    c.focal = 500;
    c.cx = 40.5;
    c.cy = 30.25;
    c.doffs = 3;
    c.baseline = 120;
    c.metresPerUnit = 1e-3;
    return c;
}

// The plane Z = kZ0 + kSlope * X (metres), seen over 81x61 pixels.
const double kZ0 = 2.0, kSlope = 0.5;
const cv::Size kSize(81, 61);

/** Depth of the plane along pixel (x, y)'s ray: Z = Z0 + a (x - cx) Z / f. */
double planeDepth(const StereoCalibration& c, int x)
{
    return kZ0 / (1.0 - kSlope * (x - c.cx) / c.focal);
}

/** The plane's left-view disparity: d = f B / Z - doffs (B in metres). */
cv::Mat planeDisparity(const StereoCalibration& c)
{
    cv::Mat d(kSize, CV_32F);
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
            d.at<float>(y, x) =
                float(c.focal * c.baseline * c.metresPerUnit / planeDepth(c, x) - c.doffs);
    return d;
}

/** Pixels with no point: the matcher's invalid value (minDisparity - 1), NaN, inf, and
disparities at or beyond infinity (d + doffs <= 0) though within the search range. */
const int kMinDisparity = -10;
const std::vector<std::pair<cv::Point, float>> kInvalid = { { { 0, 0 }, float(kMinDisparity - 1) },
                                                            { { 5, 7 }, std::nanf("") },
                                                            { { 80, 60 }, INFINITY },
                                                            { { 33, 20 }, -3.0f },
                                                            { { 34, 20 }, -4.5f } };

cv::Mat sceneDisparity(const StereoCalibration& c)
{
    cv::Mat d = planeDisparity(c);
    for (const auto& p : kInvalid) d.at<float>(p.first) = p.second;
    return d;
}

bool isInvalid(cv::Point p)
{
    for (const auto& q : kInvalid)
        if (q.first == p) return true;
    return false;
}

}  // namespace

TEST(SampleGeometry, SlantedPlaneIsRecovered)
{
    const StereoCalibration c = testCalibration();
    const cv::Mat points = cv::dt::sample::reprojectDisparity(sceneDisparity(c), c, kMinDisparity);
    ASSERT_EQ(points.type(), CV_32FC3);
    ASSERT_EQ(points.size(), kSize);
    double worst = 0;
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
        {
            const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
            if (isInvalid({ x, y }))
            {
                EXPECT_TRUE(std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]))
                    << x << "," << y;
                continue;
            }
            const double z = planeDepth(c, x);
            const cv::Vec3d expected((x - c.cx) * z / c.focal, (y - c.cy) * z / c.focal, z);
            worst = std::max(worst, cv::norm(cv::Vec3d(p) - expected) / z);
        }
    // Float disparities and float arithmetic: 1e-5 of the depth (20 um at 2 m).
    EXPECT_LT(worst, 1e-5);
    EXPECT_EQ(cv::dt::sample::countPoints(points), int(kSize.area() - kInvalid.size()));
}

TEST(SampleGeometry, DepthInMillimetres)
{
    StereoCalibration c = testCalibration();
    cv::Mat disparity = sceneDisparity(c);
    disparity.at<float>(10, 10) = float(-c.doffs + 0.5);  // Z = 0.06 * 500 / 0.5 = 120 m: clipped
    const cv::Mat depth = cv::dt::sample::depthMillimetres(
        cv::dt::sample::reprojectDisparity(disparity, c, kMinDisparity));
    ASSERT_EQ(depth.type(), CV_16UC1);
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
        {
            const int mm = depth.at<ushort>(y, x);
            if (isInvalid({ x, y }))
                EXPECT_EQ(mm, 0);
            else if (x == 10 && y == 10)
                EXPECT_EQ(mm, 65535);
            else
                EXPECT_NEAR(mm, planeDepth(c, x) * 1000.0, 0.5 + 0.03)
                    << x << "," << y;  // rounding + float
        }
}

TEST(SampleGeometry, AgreesWithReprojectImageTo3D)
{
    // Valid pixels as OpenCV reprojects them with the same Q, scaled to metres.
    const StereoCalibration c = testCalibration();
    const cv::Mat disparity = planeDisparity(c);
    cv::Mat expected;
    cv::reprojectImageTo3D(disparity, expected, cv::Mat(cv::dt::sample::reprojectionMatrix(c)),
                           false, CV_32F);
    const cv::Mat points = cv::dt::sample::reprojectDisparity(disparity, c, kMinDisparity);
    EXPECT_LT(cv::norm(points, expected * 1e-3, cv::NORM_INF), 1e-6);
}

TEST(SampleGeometry, UnknownUnitIsAnError)
{
    StereoCalibration c = testCalibration();
    c.metresPerUnit = 0;
    EXPECT_THROW(cv::dt::sample::reprojectDisparity(planeDisparity(c), c, 0), cv::Exception);
    EXPECT_THROW(cv::dt::sample::reprojectDisparity(cv::Mat(kSize, CV_16S), testCalibration(), 0),
                 cv::Exception);
}

TEST(SampleGeometry, PlyHoldsTheValidPointsWithTheirColours)
{
    const StereoCalibration c = testCalibration();
    const cv::Mat points = cv::dt::sample::reprojectDisparity(sceneDisparity(c), c, kMinDisparity);
    cv::Mat image(kSize, CV_8UC3);
    cv::randu(image, 0, 256);
    TempDir dir;
    cv::dt::sample::writePointCloud(dir / "cloud.ply", points, image);

    const sampletest::Ply ply = sampletest::readPly(dir / "cloud.ply");
    ASSERT_GE(ply.header.size(), 3u);
    EXPECT_EQ(ply.header[0], "ply");
    EXPECT_EQ(ply.header[1], "format binary_little_endian 1.0");
    const auto has = [&](const std::string& line) {
        return std::find(ply.header.begin(), ply.header.end(), line) != ply.header.end();
    };
    for (const char* line :
         { "property float x", "property float y", "property float z", "property uchar red",
           "property uchar green", "property uchar blue", "end_header" })
        EXPECT_TRUE(has(line)) << line;
    ASSERT_EQ(ply.vertices, int(kSize.area() - kInvalid.size()));
    ASSERT_EQ(int(ply.points.size()), ply.vertices);
    EXPECT_EQ(ply.trailingBytes, 0u);  // "element face 0": nothing after the vertices
    // Row by row, invalid pixels skipped; colours RGB of the BGR image.
    size_t i = 0;
    for (int y = 0; y < kSize.height; ++y)
        for (int x = 0; x < kSize.width; ++x)
        {
            if (isInvalid({ x, y })) continue;
            ASSERT_EQ(ply.points[i], points.at<cv::Vec3f>(y, x)) << x << "," << y;
            const cv::Vec3b bgr = image.at<cv::Vec3b>(y, x);
            ASSERT_EQ(ply.rgb[i], cv::Vec3b(bgr[2], bgr[1], bgr[0])) << x << "," << y;
            ++i;
        }
}

TEST(SampleGeometry, PlyWriterChecksItsArguments)
{
    const StereoCalibration c = testCalibration();
    const cv::Mat points = cv::dt::sample::reprojectDisparity(planeDisparity(c), c, 0);
    TempDir dir;
    EXPECT_THROW(
        cv::dt::sample::writePointCloud(dir / "cloud.txt", points, cv::Mat(kSize, CV_8UC3)),
        cv::Exception);
    EXPECT_THROW(
        cv::dt::sample::writePointCloud(dir / "cloud.ply", points, cv::Mat(10, 10, CV_8UC3)),
        cv::Exception);
    EXPECT_THROW(cv::dt::sample::writePointCloud(dir / "no/such/dir/cloud.ply", points,
                                                 cv::Mat(kSize, CV_8UC1)),
                 cv::Exception);
}
