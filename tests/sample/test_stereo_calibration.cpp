// SPDX-License-Identifier: Apache-2.0
// The sample's calibration reader on each format (values from the datasets' own files), and on
// broken files, whose exceptions must name the file, the line or key and what is expected.
#include "sample_test_util.hpp"
#include "stereo_calibration.hpp"

#include <opencv2/calib3d.hpp>

using cv::dt::sample::loadCalibration;
using cv::dt::sample::readCalibration;
using cv::dt::sample::StereoCalibration;
using sampletest::TempDir;
using sampletest::writeText;

namespace {

// KITTI raw 2011_09_26 calib_cam_to_cam.txt (excerpt).
const char* const kKittiRaw =
    "calib_time: 09-Jan-2012 13:57:47\n"
    "corner_dist: 9.950000e-02\n"
    "S_rect_02: 1.242000e+03 3.750000e+02\n"
    "P_rect_02: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 "
    "1.728540e+02 2.163791e-01 0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n"
    "P_rect_03: 7.215377e+02 0.000000e+00 6.095593e+02 -3.395242e+02 0.000000e+00 7.215377e+02 "
    "1.728540e+02 2.199936e+00 0.000000e+00 0.000000e+00 1.000000e+00 2.729905e-03\n";

// KITTI odometry sequence 00 calib.txt (P0 and P1 are the grey cameras, Tr left out).
const char* const kKittiOdometry = "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 "
                                   "0.000000000000e+00 0.000000000000e+00 "
                                   "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 "
                                   "0.000000000000e+00 0.000000000000e+00 "
                                   "1.000000000000e+00 0.000000000000e+00\n"
                                   "P2: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 "
                                   "4.538225000000e+01 0.000000000000e+00 "
                                   "7.188560000000e+02 1.852157000000e+02 -1.130887000000e-01 "
                                   "0.000000000000e+00 0.000000000000e+00 "
                                   "1.000000000000e+00 3.779761000000e-03\n"
                                   "P3: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 "
                                   "-3.372877000000e+02 0.000000000000e+00 "
                                   "7.188560000000e+02 1.852157000000e+02 2.369057000000e+00 "
                                   "0.000000000000e+00 0.000000000000e+00 "
                                   "1.000000000000e+00 4.915215000000e-03\n";

// Middlebury 2014 Adirondack calib.txt.
const char* const kMiddlebury = "cam0=[4161.221 0 1445.577; 0 4161.221 984.686; 0 0 1]\n"
                                "cam1=[4161.221 0 1654.636; 0 4161.221 984.686; 0 0 1]\n"
                                "doffs=209.059\nbaseline=176.252\nwidth=2880\nheight=1988\nndisp="
                                "290\nisint=0\nvmin=33\nvmax=218\n"
                                "dyavg=0.408\ndymax=1.923\n";

/** The message of the cv::Exception that f throws ("" if none). */
template <class F> std::string errorOf(F f)
{
    try
    {
        f();
    }
    catch (const cv::Exception& e)
    {
        return e.msg;
    }
    return "";
}

#define EXPECT_MESSAGE_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

}  // namespace

/** Checks every field; the baseline within 1e-12 (it is a quotient), the rest exactly. */
void expectCalibration(const StereoCalibration& c, const char* format, double focal, double cx,
                       double cy, double doffs, double baseline, double metresPerUnit)
{
    EXPECT_EQ(c.format, format);
    EXPECT_DOUBLE_EQ(c.focal, focal);
    EXPECT_DOUBLE_EQ(c.cx, cx);
    EXPECT_DOUBLE_EQ(c.cy, cy);
    EXPECT_DOUBLE_EQ(c.doffs, doffs);
    EXPECT_NEAR(c.baseline, baseline, 1e-12);
    EXPECT_DOUBLE_EQ(c.metresPerUnit, metresPerUnit);
}

TEST(SampleCalibration, KittiRawUsesColourCamerasTwoAndThree)
{
    TempDir dir;
    // Baseline (P_rect_02(0,3) - P_rect_03(0,3)) / f = 0.5327 m.
    expectCalibration(readCalibration(writeText(dir / "calib_cam_to_cam.txt", kKittiRaw)),
                      "kitti-raw", 721.5377, 609.5593, 172.854, 0.0,
                      (44.85728 + 339.5242) / 721.5377, 1.0);
}

TEST(SampleCalibration, KittiCalibTxt)
{
    TempDir dir;
    expectCalibration(readCalibration(writeText(dir / "calib.txt", kKittiOdometry)), "kitti",
                      718.856, 607.1928, 185.2157, 0.0, (45.38225 + 337.2877) / 718.856, 1.0);
}

TEST(SampleCalibration, Middlebury2014)
{
    TempDir dir;
    expectCalibration(readCalibration(writeText(dir / "calib.txt", kMiddlebury)), "middlebury2014",
                      4161.221, 1445.577, 984.686, 209.059, 176.252, 1e-3);
}

/** Writes intrinsics.yml and extrinsics.yml as OpenCV's stereo_calib sample does, from a rig
with a 62 mm baseline; returns Q. */
cv::Mat writeOpenCVFiles(const TempDir& dir, bool withProjections)
{
    const cv::Matx33d m1(700, 0, 318, 0, 702, 241, 0, 0, 1), m2(705, 0, 325, 0, 703, 236, 0, 0, 1);
    const cv::Mat d1 = cv::Mat::zeros(1, 5, CV_64F), d2 = cv::Mat::zeros(1, 5, CV_64F);
    const cv::Mat r = cv::Mat::eye(3, 3, CV_64F), t = (cv::Mat_<double>(3, 1) << -62.0, 0.0, 0.0);
    cv::Mat r1, r2, p1, p2, q;
    // Without CALIB_ZERO_DISPARITY the rectified principal points differ: doffs != 0.
    cv::stereoRectify(m1, d1, m2, d2, cv::Size(640, 480), r, t, r1, r2, p1, p2, q, 0, -1);
    cv::FileStorage in(dir / "intrinsics.yml", cv::FileStorage::WRITE);
    in << "M1" << cv::Mat(m1) << "D1" << d1 << "M2" << cv::Mat(m2) << "D2" << d2;
    cv::FileStorage ex(dir / "extrinsics.yml", cv::FileStorage::WRITE);
    ex << "R" << r << "T" << t << "R1" << r1 << "R2" << r2;
    if (withProjections) ex << "P1" << p1 << "P2" << p2;
    ex << "Q" << q;
    return q;
}

TEST(SampleCalibration, OpenCVExtrinsicsGiveStereoRectifysQ)
{
    for (bool withProjections : { true, false })
    {
        TempDir dir;
        const cv::Mat q = writeOpenCVFiles(dir, withProjections);
        const StereoCalibration c =
            loadCalibration("", dir / "intrinsics.yml", dir / "extrinsics.yml", "mm");
        EXPECT_EQ(c.format, "opencv");
        EXPECT_NEAR(c.baseline, 62.0, 1e-9);
        EXPECT_DOUBLE_EQ(c.metresPerUnit, 1e-3);
        EXPECT_GT(std::abs(c.doffs), 1.0);  // the case that needs doffs
        const cv::Matx44d ours = cv::dt::sample::reprojectionMatrix(c);
        EXPECT_LT(cv::norm(cv::Mat(ours), q, cv::NORM_INF), 1e-9) << "P1/P2: " << withProjections;
        // --calib=extrinsics.yml reads the same file alone; its unit is unknown.
        const StereoCalibration alone = readCalibration(dir / "extrinsics.yml");
        EXPECT_DOUBLE_EQ(alone.focal, c.focal);
        EXPECT_DOUBLE_EQ(alone.metresPerUnit, 0.0);
    }
}

TEST(SampleCalibration, BrokenTextFilesNameFileLineAndExpectation)
{
    TempDir dir;
    std::string kitti = kKittiOdometry;
    const std::string p3 = kitti.substr(kitti.find("P3:"));
    const std::string noP3 = writeText(dir / "no_p3.txt", kitti.substr(0, kitti.find("P3:")));
    std::string msg = errorOf([&] { readCalibration(noP3); });
    EXPECT_MESSAGE_HAS(msg, noP3);
    EXPECT_MESSAGE_HAS(msg, "key P3");
    EXPECT_MESSAGE_HAS(msg, "12 numbers");

    const std::string shortP2 = writeText(dir / "short.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1\n" + p3);
    msg = errorOf([&] { readCalibration(shortP2); });
    EXPECT_MESSAGE_HAS(msg, "line 1 (P2)");
    EXPECT_MESSAGE_HAS(msg, "has 11 numbers");

    const std::string word =
        writeText(dir / "word.txt", kitti.substr(0, kitti.find("P3:")) + "P3: 1 x\n");
    msg = errorOf([&] { readCalibration(word); });
    EXPECT_MESSAGE_HAS(msg, "line 3 (P3)");
    EXPECT_MESSAGE_HAS(msg, "'x' is not a finite number");
    msg = errorOf([&] { readCalibration(writeText(dir / "twice.txt", kitti + p3)); });
    EXPECT_MESSAGE_HAS(msg, "line 4");
    EXPECT_MESSAGE_HAS(msg, "first on line 3");

    // Left and right swapped: the right camera would be on the left.
    std::string swapped = kKittiOdometry;
    const size_t a = swapped.find("P2:"), b = swapped.find("P3:");
    swapped = swapped.substr(0, a) + "P2:" + swapped.substr(b + 3) +
              "P3:" + swapped.substr(a + 3, b - a - 3);
    msg = errorOf([&] { readCalibration(writeText(dir / "swapped.txt", swapped)); });
    EXPECT_MESSAGE_HAS(msg, "not to the right");

    std::string mb = kMiddlebury;
    mb.replace(mb.find("baseline=176.252"), 16, "baseline=-1");
    msg = errorOf([&] { readCalibration(writeText(dir / "mb.txt", mb)); });
    EXPECT_MESSAGE_HAS(msg, "key baseline");
    msg = errorOf([&] { readCalibration(writeText(dir / "mb2.txt", "cam0=[1 0 2; 0 1 3]\n")); });
    EXPECT_MESSAGE_HAS(msg, "line 1 (cam0)");
    EXPECT_MESSAGE_HAS(msg, "3x3 camera matrix");

    msg = errorOf([&] { readCalibration(writeText(dir / "other.txt", "focal: 3\n")); });
    EXPECT_MESSAGE_HAS(msg, "unknown calibration format");
    msg = errorOf([&] { readCalibration(dir / "missing.txt"); });
    EXPECT_MESSAGE_HAS(msg, "cannot open");
}

TEST(SampleCalibration, OpenCVRectificationIsReadBack)
{
    TempDir dir;
    writeOpenCVFiles(dir, true);
    const cv::dt::sample::OpenCVRectification r =
        cv::dt::sample::readOpenCVRectification(dir / "intrinsics.yml", dir / "extrinsics.yml");
    cv::FileStorage in(dir / "intrinsics.yml", cv::FileStorage::READ),
        ex(dir / "extrinsics.yml", cv::FileStorage::READ);
    const auto same = [](const cv::Mat& a, const cv::FileNode& b) {
        return cv::norm(a, b.mat(), cv::NORM_INF) == 0;
    };
    EXPECT_TRUE(same(r.m1, in["M1"]) && same(r.d1, in["D1"]) && same(r.m2, in["M2"]) &&
                same(r.d2, in["D2"]));
    EXPECT_TRUE(same(r.r1, ex["R1"]) && same(r.r2, ex["R2"]) && same(r.p1, ex["P1"]) &&
                same(r.p2, ex["P2"]));
}

TEST(SampleCalibration, BrokenOpenCVFilesAndFlags)
{
    TempDir dir;
    writeOpenCVFiles(dir, true);
    // -i and -e swapped: the intrinsics have no P1/P2/Q, the extrinsics no M1/M2.
    std::string msg =
        errorOf([&] { loadCalibration("", dir / "extrinsics.yml", dir / "intrinsics.yml", ""); });
    EXPECT_MESSAGE_HAS(msg, "neither P1 and P2 nor Q");
    msg = errorOf([&] {
        cv::dt::sample::readOpenCVRectification(dir / "extrinsics.yml", dir / "intrinsics.yml");
    });
    EXPECT_MESSAGE_HAS(msg, "key M1");
    EXPECT_MESSAGE_HAS(msg, "intrinsics file");
    {
        cv::FileStorage fs(dir / "bad_d.yml", cv::FileStorage::WRITE);
        fs << "M1" << cv::Mat::eye(3, 3, CV_64F) << "D1" << cv::Mat::zeros(2, 3, CV_64F);
        fs << "M2" << cv::Mat::eye(3, 3, CV_64F) << "D2" << cv::Mat::zeros(1, 5, CV_64F);
    }
    msg = errorOf([&] {
        cv::dt::sample::readOpenCVRectification(dir / "bad_d.yml", dir / "extrinsics.yml");
    });
    EXPECT_MESSAGE_HAS(msg, "key D1");
    EXPECT_MESSAGE_HAS(msg, "distortion coefficients");
    {
        cv::FileStorage fs(dir / "bad_q.yml", cv::FileStorage::WRITE);
        fs << "Q" << cv::Mat::eye(3, 3, CV_64F);
    }
    msg = errorOf([&] { readCalibration(dir / "bad_q.yml"); });
    EXPECT_MESSAGE_HAS(msg, "key Q");
    EXPECT_MESSAGE_HAS(msg, "4x4");
    msg = errorOf([&] { readCalibration(writeText(dir / "broken.yml", "%YAML:1.0\nQ: [1, 2\n")); });
    EXPECT_MESSAGE_HAS(msg, "broken.yml");

    msg = errorOf([&] { loadCalibration(dir / "extrinsics.yml", "", dir / "extrinsics.yml", ""); });
    EXPECT_MESSAGE_HAS(msg, "not both");
    msg = errorOf([&] { loadCalibration("", dir / "intrinsics.yml", "", ""); });
    EXPECT_MESSAGE_HAS(msg, "needs -e");
    msg = errorOf([&] { loadCalibration(dir / "extrinsics.yml", "", "", "inch"); });
    EXPECT_MESSAGE_HAS(msg, "expected m, cm or mm");
}
