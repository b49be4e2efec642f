// SPDX-License-Identifier: Apache-2.0
// stereo_dt_match run as a user runs it, on a synthetic fronto-parallel plane at 1 m (8 px of
// disparity through a 100 px focal length and an 80 mm baseline): a side-by-side MJPG video, an
// image sequence and a still pair in, depth PNGs and PLY point clouds out; and its error exits.
#include "sample_test_util.hpp"
#include "test_common.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

using sampletest::TempDir;

namespace {

const cv::Size kView(96, 64);
const int kDisparity = 8;
// Middlebury 2014 calib.txt: Z = f B / (d + doffs) = 100 * 80 mm / 8 = 1000 mm.
const char* const kCalib = "cam0=[100 0 47.5; 0 100 31.5; 0 0 1]\ncam1=[100 0 47.5; 0 100 31.5; 0 "
                           "0 1]\ndoffs=0\nbaseline=80\n";
const std::string kSample = OPENCV_DT_SAMPLE;
// One size and range for every run, so that the OpenCL programs are built once.
const std::string kRange = " --max-disparity=16";

/** Frame i of the scene: a textured plane (smoothed, so that MJPG keeps its texture). */
void scenePair(int i, cv::Mat& left, cv::Mat& right)
{
    dttest::shiftedPair(kView, CV_8UC3, kDisparity, 1000 + i, left, right);
    cv::GaussianBlur(left, left, cv::Size(), 1.0);
    cv::GaussianBlur(right, right, cv::Size(), 1.0);
}

/** Share of pixels whose depth is within 2 % of 1 m (the plane), and checks the PLY written
beside it holds one vertex per pixel with a depth. */
double planeShare(const std::string& depthPath, const std::string& plyPath)
{
    const cv::Mat depth = cv::imread(depthPath, cv::IMREAD_UNCHANGED);
    EXPECT_EQ(depth.type(), CV_16UC1) << depthPath;
    EXPECT_EQ(depth.size(), kView) << depthPath;
    if (depth.type() != CV_16UC1) return 0;
    EXPECT_EQ(sampletest::readPly(plyPath).vertices, cv::countNonZero(depth)) << plyPath;
    cv::Mat onPlane;
    cv::inRange(depth, 980, 1020, onPlane);
    return double(cv::countNonZero(onPlane)) / depth.total();
}

/** Writes frame 0 as left.png and right.png; returns the sample's arguments for them. */
std::string writeStillPair(const TempDir& dir)
{
    cv::Mat l, r;
    scenePair(0, l, r);
    EXPECT_TRUE(cv::imwrite(dir / "left.png", l));
    EXPECT_TRUE(cv::imwrite(dir / "right.png", r));
    return (dir / "left.png") + " " + (dir / "right.png") + kRange;
}

int runSample(const TempDir& dir, const std::string& args, std::string& output)
{
    return sampletest::runCommand(kSample + " " + args, dir / "log.txt", output);
}

}  // namespace

TEST(SampleEndToEnd, SideBySideVideoGivesDepthAndPointCloudPerFrame)
{
    TempDir dir;
    {
        cv::VideoWriter writer(dir / "sbs.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                               cv::Size(2 * kView.width, kView.height));
        ASSERT_TRUE(writer.isOpened());
        for (int i = 0; i < 3; ++i)
        {
            cv::Mat l, r, frame;
            scenePair(i, l, r);
            cv::hconcat(l, r, frame);
            writer.write(frame);
        }
    }
    sampletest::writeText(dir / "calib.txt", kCalib);
    std::string out;
    ASSERT_EQ(runSample(dir,
                        "--video=" + (dir / "sbs.avi") + kRange + " --calib=" +
                            (dir / "calib.txt") + " --depth=" + (dir / "depth_%03d.png") +
                            " --pointcloud=" + (dir / "cloud_%03d.ply") +
                            " --disparity=" + (dir / "disp_%03d.png"),
                        out),
              0)
        << out;
    EXPECT_NE(out.find("frames: 3"), std::string::npos) << out;
    EXPECT_NE(out.find("fps; whole loop"), std::string::npos) << out;
    for (int i = 0; i < 3; ++i)
    {
        const std::string n = cv::format("%03d", i);
        EXPECT_TRUE(std::filesystem::exists(dir / ("disp_" + n + ".png")));
        // MJPG-compressed texture: most of the plane within 2 % (0.16 px of disparity).
        EXPECT_GT(planeShare(dir / ("depth_" + n + ".png"), dir / ("cloud_" + n + ".ply")), 0.8)
            << "frame " << i;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "depth_003.png"));
}

TEST(SampleEndToEnd, ImageSequencesAndMaxFrames)
{
    TempDir dir;
    for (int i = 0; i < 3; ++i)
    {
        cv::Mat l, r;
        scenePair(i, l, r);
        ASSERT_TRUE(cv::imwrite(dir / cv::format("left_%02d.png", i), l));
        ASSERT_TRUE(cv::imwrite(dir / cv::format("right_%02d.png", i), r));
    }
    sampletest::writeText(dir / "calib.txt", kCalib);
    std::string out;
    ASSERT_EQ(runSample(dir,
                        (dir / "left_%02d.png") + " " + (dir / "right_%02d.png") + kRange +
                            " --max-frames=2" + " --calib=" + (dir / "calib.txt") + " --depth=" +
                            (dir / "depth_%d.png") + " --pointcloud=" + (dir / "cloud_%d.ply"),
                        out),
              0)
        << out;
    EXPECT_NE(out.find("frames: 2"), std::string::npos) << out;
    for (int i = 0; i < 2; ++i)
        EXPECT_GT(
            planeShare(dir / cv::format("depth_%d.png", i), dir / cv::format("cloud_%d.ply", i)),
            0.9);
    EXPECT_FALSE(std::filesystem::exists(dir / "depth_2.png"));
}

TEST(SampleEndToEnd, StillPairWithCalibration)
{
    TempDir dir;
    const std::string pair = writeStillPair(dir);
    sampletest::writeText(dir / "calib.txt", kCalib);
    std::string out;
    ASSERT_EQ(runSample(dir,
                        pair + " --calib=" + (dir / "calib.txt") + " --depth=" +
                            (dir / "depth.png") + " --pointcloud=" + (dir / "cloud.ply"),
                        out),
              0)
        << out;
    EXPECT_NE(out.find("calibration: middlebury2014"), std::string::npos) << out;
    EXPECT_NE(out.find("3D: "), std::string::npos) << out;
    EXPECT_GT(planeShare(dir / "depth.png", dir / "cloud.ply"), 0.9);
}

TEST(SampleEndToEnd, OpenCVFilesRectifyAndReproject)
{
    // The scene's rig in OpenCV's stereo_calib files: no distortion nor rotation, so that the
    // rectified views are the pair itself (a rectified rig of OpenCV's stereo_calib sample).
    TempDir dir;
    const std::string pair = writeStillPair(dir);
    const cv::Mat m = (cv::Mat_<double>(3, 3) << 100, 0, 47.5, 0, 100, 31.5, 0, 0, 1),
                  d = cv::Mat::zeros(1, 5, CV_64F);
    const cv::Mat rotation = cv::Mat::eye(3, 3, CV_64F), t = (cv::Mat_<double>(3, 1) << -80, 0, 0);
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(m, d, m, d, kView, rotation, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                      -1);
    {
        cv::FileStorage in(dir / "intrinsics.yml", cv::FileStorage::WRITE);
        in << "M1" << m << "D1" << d << "M2" << m << "D2" << d;
        cv::FileStorage ex(dir / "extrinsics.yml", cv::FileStorage::WRITE);
        ex << "R" << rotation << "T" << t << "R1" << r1 << "R2" << r2 << "P1" << p1 << "P2" << p2
           << "Q" << q;
    }
    const std::string files = " -i=" + (dir / "intrinsics.yml") + " -e=" + (dir / "extrinsics.yml");
    std::string out;
    ASSERT_EQ(runSample(dir,
                        pair + files + " --calib-unit=mm --depth=" + (dir / "depth.png") +
                            " --pointcloud=" + (dir / "cloud.ply"),
                        out),
              0)
        << out;
    EXPECT_NE(out.find("rectifying the views"), std::string::npos) << out;
    EXPECT_GT(planeShare(dir / "depth.png", dir / "cloud.ply"), 0.9);
    // OpenCV's files do not say their unit.
    EXPECT_EQ(
        runSample(dir, pair + " -e=" + (dir / "extrinsics.yml") + " --depth=" + (dir / "depth.png"),
                  out),
        1);
    EXPECT_NE(out.find("--calib-unit"), std::string::npos) << out;
}

TEST(SampleEndToEnd, ErrorsExitWithAMessage)
{
    TempDir dir;
    sampletest::writeText(dir / "calib.txt", kCalib);
    for (int i = 0; i < 2; ++i)
    {
        cv::Mat l, r;
        scenePair(i, l, r);
        ASSERT_TRUE(cv::imwrite(dir / cv::format("l_%d.png", i), l));
        if (i == 0) ASSERT_TRUE(cv::imwrite(dir / cv::format("r_%d.png", i), r));
        ASSERT_TRUE(cv::imwrite(dir / cv::format("odd_%d.png", i), l.colRange(0, 95)));
    }
    const std::string seq = (dir / "l_%d.png") + " " + (dir / "r_%d.png") + kRange;
    const std::vector<std::pair<std::string, std::string>> cases = {
        { seq, "the sequences differ in length" },
        { "--video=" + (dir / "odd_%d.png") + kRange, "must have an even width" },
        { "--video=" + (dir / "missing.avi"), "no such file" },
        { "--video=" + (dir / "calib.txt"), "not an image or video OpenCV can decode" },
        { seq + " --calib=" + (dir / "calib.txt") + " --depth=" + (dir / "depth.png"),
          "is not a frame pattern" },
        { seq + " --depth=" + (dir / "depth_%d.png"), "need the calibration" },
        { seq + " --calib=" + (dir / "l_0.png"), "unknown calibration format" },
        { "--video=" + (dir / "odd_%d.png") + " " + seq, "not both" },
    };
    for (const auto& c : cases)
    {
        std::string out;
        EXPECT_EQ(runSample(dir, c.first, out), 1) << c.first << "\n" << out;
        EXPECT_NE(out.find("error: "), std::string::npos) << c.first << "\n" << out;
        EXPECT_NE(out.find(c.second), std::string::npos) << c.first << "\n" << out;
    }
}
