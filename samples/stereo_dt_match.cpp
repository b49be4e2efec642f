// SPDX-License-Identifier: Apache-2.0
// stereo_dt_match: disparity of a rectified pair with cv::dt::StereoDTMatcher, in the style of
// OpenCV's samples/cpp/stereo_match.cpp.
//
//   stereo_dt_match LEFT RIGHT [--max-disparity=N] [--min-disparity=N]
//                   [--disparity=OUT.pfm|OUT.png] [--color=OUT.png] [--gt=GT --gt-scale=S]
//                   [--no-lr] [--cpu] [--weights=MODEL.safetensors]
//                   [--calib=FILE | -i=intrinsics.yml -e=extrinsics.yml] [--calib-unit=m|cm|mm]
//                   [--pointcloud=OUT.ply] [--depth=OUT.png]
//   stereo_dt_match --video=SIDE_BY_SIDE.avi | LEFT_%06d.png RIGHT_%06d.png  [--max-frames=N]
//                   [outputs as above, each a pattern with one %d: --disparity=disp_%06d.png ...]
#include "sample_3d_video.hpp"

#include <opencv_dt/opencv_dt.hpp>

#include "cli.hpp"
#include "disparity_io.hpp"
#include "metrics.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <iostream>

using namespace cv;

namespace {

const char* const kKeys =
    "{@left         |       | left image (reference), or a sequence of them: a printf pattern such "
    "as left_%06d.png}"
    "{@right        |       | right image, or a sequence of them (right_%06d.png)}"
    "{max-disparity | 128   | number of disparities searched (numDisparities, as in OpenCV's "
    "stereo_match)}"
    "{min-disparity | 0     | smallest disparity searched}"
    "{disparity     |       | write the disparity: .pfm (float pixels) or .png (16-bit, "
    "disparity*256, 0 = invalid)}"
    "{color         |       | write a colourized disparity map (.png)}"
    "{gt            |       | ground-truth disparity (PNG/PGM/PFM) to evaluate against}"
    "{gt-scale      | 1     | divide the ground truth's stored values by this (e.g. 256 for KITTI, "
    "4 for teddy)}"
    "{no-lr         |       | no left-right check and fill}"
    "{cpu           |       | run the C++ reference path instead of OpenCL}"
    "{weights       |       | learned edge weights: a safetensors file (docs/weights-format.md) or "
    "builtin:<name> (the embedded model, see models/README.md); prints the model and the time per "
    "stage}"
    "{calib         |       | calibration of the rectified pair: KITTI calib_cam_to_cam.txt "
    "(P_rect_02/03) or calib.txt (P2/P3), Middlebury 2014 calib.txt (cam0, cam1, doffs, baseline), "
    "or an OpenCV .yml/.xml with P1, P2 or Q (cv::stereoRectify)}"
    "{i             |       | OpenCV stereo_match's intrinsics.yml (M1, D1, M2, D2), with -e: the "
    "raw views are then undistorted and rectified (R1, P1 / R2, P2) before matching, as in "
    "OpenCV's sample}"
    "{e             |       | OpenCV stereo_match's extrinsics.yml (R, T, R1, R2, P1, P2, Q): the "
    "rectified geometry; alone, the views must already be rectified}"
    "{calib-unit    |       | length unit of the calibration's baseline: m, cm or mm (KITTI: m, "
    "Middlebury: mm; needed for OpenCV files)}"
    "{pointcloud    |       | write the 3D points as a binary PLY (x, y, z float in metres, left "
    "camera frame; red, green, blue uchar), pixels without a disparity left out; needs --calib or "
    "-e}"
    "{depth         |       | write the depth as a 16-bit PNG in millimetres (0 = no depth, "
    "clipped at 65535); needs --calib or -e}"
    "{video         |       | side-by-side stereo video (left half = left view), read with "
    "cv::VideoCapture, instead of LEFT RIGHT; LEFT and RIGHT may also be two image sequences, "
    "printf patterns numbered from 0 or 1 (left_%06d.png). Outputs are then one file per frame: "
    "patterns with one %d, numbered from 0}"
    "{max-frames    | 0     | video or sequences: stop after this many frames (0 = all)}"
    "{help h        |       | print this help}";

bool endsWith(const std::string& s, const std::string& suffix)
{
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void writeImage(const std::string& path, const Mat& img)
{
    if (!imwrite(path, img)) CV_Error(Error::StsError, "cannot write " + path);
}

void writeDisparity(const std::string& path, const Mat& disp, int minDisparity)
{
    const Mat valid = disp > float(minDisparity) - 0.5f;
    if (endsWith(path, ".pfm"))
    {
        Mat out = disp.clone();
        out.setTo(std::numeric_limits<float>::infinity(), ~valid);  // PFM: inf = invalid
        dt::eval::writePFM(path, out);
        return;
    }
    // KITTI convention: uint16 = disparity * 256, 0 = invalid (negative disparities clipped).
    Mat out;
    disp.convertTo(out, CV_16U, 256.0);
    out.setTo(0, ~valid);
    writeImage(path, out);
}

void writeColor(const std::string& path, const Mat& disp, int minDisparity, int numDisparities)
{
    Mat n, color;
    disp.convertTo(n, CV_8U, 255.0 / numDisparities, -255.0 * minDisparity / numDisparities);
    applyColorMap(n, color, COLORMAP_JET);
    color.setTo(Scalar::all(0), disp < float(minDisparity) - 0.5f);
    writeImage(path, color);
}

// The evaluation tool's reader and metrics: PFM scale = byte order only; no pixel with GT is an
// error; pixels without a disparity count as errors (EPE over the others).
void evaluate(const Mat& disp, const std::string& gtPath, double gtScale, int minDisparity)
{
    const Mat gt = dt::eval::readDisparityGT(gtPath, dt::eval::gtFormatOf(gtPath), gtScale);
    if (gt.size() != disp.size())
        CV_Error(Error::StsUnmatchedSizes, "the ground truth and the images differ in size");
    const dt::eval::ErrorStats e =
        dt::eval::computeErrorStats(dt::eval::toFloatDisparity(disp, minDisparity), gt);
    std::printf("ground truth: %lld pixels  bad-1 %.2f%%  bad-2 %.2f%%  bad-3 %.2f%%  D1 %.2f%%  "
                "EPE %.3f px\n",
                (long long)e.count, e.bad1, e.bad2, e.bad3, e.d1, e.epe);
}

// Output files are checked before the work, so that a typo does not cost the run.
void checkOutputs(const CommandLineParser& parser)
{
    for (const char* flag : { "disparity", "color", "depth", "pointcloud" })
        if (!parser.get<std::string>(flag).empty())
            dt::cli::checkOutputFile(parser.get<std::string>(flag), flag);
}

}  // namespace

int main(int argc, char** argv)
{
    CommandLineParser parser(argc, argv, kKeys);
    parser.about("Dense stereo with cv::dt::StereoDTMatcher (domain-transform cost aggregation)");
    const bool videoMode = dt::sample::isVideoMode(parser);
    if (parser.has("help") || (argc < 3 && !videoMode))
    {
        parser.printMessage();
        return argc < 3 && !parser.has("help") ? 1 : 0;
    }
    const std::string leftPath = parser.get<std::string>("@left"),
                      rightPath = parser.get<std::string>("@right");
    const std::string dispPath = parser.get<std::string>("disparity"),
                      colorPath = parser.get<std::string>("color");
    const std::string gtPath = parser.get<std::string>("gt");
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    try
    {
        const int numDisparities = dt::cli::intFlag(parser, "max-disparity", 1, 4094);
        const int minDisparity = dt::cli::intFlag(parser, "min-disparity", -2047, 2047);
        const double gtScale = dt::cli::realFlag(parser, "gt-scale", 1e-9, 1e9);
        checkOutputs(parser);
        Ptr<dt::StereoDTMatcher> matcher =
            dt::StereoDTMatcher::create(numDisparities, minDisparity);
        if (parser.has("no-lr")) matcher->setDisp12MaxDiff(-1);
        if (parser.has("cpu")) matcher->setExecutionMode(dt::StereoDTMatcher::EXEC_REFERENCE);
        const std::string weights = parser.get<std::string>("weights");
        if (!weights.empty())
        {
            matcher->setWeights(weights);
            std::printf("model: %s\n", matcher->getWeightsInfo().c_str());
        }
        const dt::sample::ThreeDOptions threeD = dt::sample::readThreeDOptions(parser);
        // frame < 0: a still pair, the paths as given; else the frame's files of the patterns.
        const auto writeOutputs = [&](int frame, const Mat& left, const Mat& disp) {
            if (!dispPath.empty())
                writeDisparity(dt::sample::outputPath(dispPath, frame), disp, minDisparity);
            if (!colorPath.empty())
                writeColor(dt::sample::outputPath(colorPath, frame), disp, minDisparity,
                           numDisparities);
            dt::sample::writeThreeD(threeD, frame, left, disp, minDisparity);
        };
        if (videoMode)
        {
            if (!gtPath.empty())
                CV_Error(Error::StsBadArg, "--gt is for a still pair, not for video input");
            dt::sample::runVideo(parser, *matcher, threeD,
                                 { dispPath, colorPath, threeD.depth, threeD.pointcloud },
                                 writeOutputs);
            return 0;
        }
        Mat left = imread(leftPath, IMREAD_COLOR), right = imread(rightPath, IMREAD_COLOR);
        if (left.empty() || right.empty())
        {
            std::cerr << "cannot read " << (left.empty() ? leftPath : rightPath) << "\n";
            return 1;
        }
        dt::sample::rectifyIfAsked(threeD, left, right);

        Mat_<float> disp;
        matcher->compute(left, right, disp);  // warm-up: builds the OpenCL programs
        TickMeter tm;
        tm.start();
        matcher->compute(left, right, disp);
        tm.stop();
        std::printf("device: %s\n", matcher->getDeviceInfo().c_str());
        std::printf("compute(): %.1f ms for %dx%d, %d disparities from %d\n", tm.getTimeMilli(),
                    left.cols, left.rows, numDisparities, minDisparity);
        if (!weights.empty())
        {
            // One more run that waits after every stage, to report where the time goes.
            matcher->setProfiling(true);
            matcher->compute(left, right, disp);
            // Host time per stage, and on OpenCL the device time from profiling events.
            const auto host = matcher->getStageTimes(), device = matcher->getStageDeviceTimes();
            for (size_t i = 0; i < host.size(); ++i)
                if (i < device.size())
                    std::printf("  %-40s %8.1f ms (device %8.1f ms)\n", host[i].first.c_str(),
                                host[i].second, device[i].second);
                else
                    std::printf("  %-40s %8.1f ms\n", host[i].first.c_str(), host[i].second);
            if (matcher->getDeviceMemoryUsage() > 0)
                std::printf("  device memory held: %.1f MiB\n",
                            matcher->getDeviceMemoryUsage() / 1048576.0);
        }

        writeOutputs(-1, left, disp);
        if (!gtPath.empty()) evaluate(disp, gtPath, gtScale, minDisparity);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << e.msg << "\n";
        return 1;
    }
    catch (const std::exception& e)  // e.g. std::bad_alloc, std::filesystem errors
    {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
