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

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <iostream>

using namespace cv;

namespace {

const char* const kKeys =
    "{@left         |       | left image (reference), or a sequence of them: a printf pattern such as left_%06d.png}"
    "{@right        |       | right image, or a sequence of them (right_%06d.png)}"
    "{max-disparity | 128   | number of disparities searched (numDisparities, as in OpenCV's stereo_match)}"
    "{min-disparity | 0     | smallest disparity searched}"
    "{disparity     |       | write the disparity: .pfm (float pixels) or .png (16-bit, disparity*256, 0 = invalid)}"
    "{color         |       | write a colourized disparity map (.png)}"
    "{gt            |       | ground-truth disparity (PNG/PGM/PFM) to evaluate against}"
    "{gt-scale      | 1     | divide the ground truth's stored values by this (e.g. 256 for KITTI, 4 for teddy)}"
    "{no-lr         |       | no left-right check and fill}"
    "{cpu           |       | run the C++ reference path instead of OpenCL}"
    "{weights       |       | learned edge weights: a safetensors file (docs/weights-format.md) or builtin:<name> (the embedded model, see models/README.md); prints the model and the time per stage}"
    "{calib         |       | calibration of the rectified pair: KITTI calib_cam_to_cam.txt (P_rect_02/03) or calib.txt (P2/P3), Middlebury 2014 calib.txt (cam0, cam1, doffs, baseline), or an OpenCV .yml/.xml with P1, P2 or Q (cv::stereoRectify)}"
    "{i             |       | OpenCV stereo_match's intrinsics.yml (M1, D1, M2, D2), with -e: the raw views are then undistorted and rectified (R1, P1 / R2, P2) before matching, as in OpenCV's sample}"
    "{e             |       | OpenCV stereo_match's extrinsics.yml (R, T, R1, R2, P1, P2, Q): the rectified geometry; alone, the views must already be rectified}"
    "{calib-unit    |       | length unit of the calibration's baseline: m, cm or mm (KITTI: m, Middlebury: mm; needed for OpenCV files)}"
    "{pointcloud    |       | write the 3D points as a binary PLY (x, y, z float in metres, left camera frame; red, green, blue uchar), pixels without a disparity left out; needs --calib or -e}"
    "{depth         |       | write the depth as a 16-bit PNG in millimetres (0 = no depth, clipped at 65535); needs --calib or -e}"
    "{video         |       | side-by-side stereo video (left half = left view), read with cv::VideoCapture, instead of LEFT RIGHT; LEFT and RIGHT may also be two image sequences, printf patterns numbered from 0 or 1 (left_%06d.png). Outputs are then one file per frame: patterns with one %d, numbered from 0}"
    "{max-frames    | 0     | video or sequences: stop after this many frames (0 = all)}"
    "{help h        |       | print this help}";

bool endsWith(const std::string& s, const std::string& suffix)
{
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void writeDisparity(const std::string& path, const Mat& disp, int minDisparity)
{
    const Mat valid = disp > float(minDisparity) - 0.5f;
    if (endsWith(path, ".pfm"))
    {
        Mat out = disp.clone();
        out.setTo(std::numeric_limits<float>::infinity(), ~valid);  // PFM: inf = invalid
        CV_Assert(imwrite(path, out));
        return;
    }
    // KITTI convention: uint16 = disparity * 256, 0 = invalid (negative disparities clipped).
    Mat out;
    disp.convertTo(out, CV_16U, 256.0);
    out.setTo(0, ~valid);
    CV_Assert(imwrite(path, out));
}

void writeColor(const std::string& path, const Mat& disp, int minDisparity, int numDisparities)
{
    Mat n, color;
    disp.convertTo(n, CV_8U, 255.0 / numDisparities, -255.0 * minDisparity / numDisparities);
    applyColorMap(n, color, COLORMAP_JET);
    color.setTo(Scalar::all(0), disp < float(minDisparity) - 0.5f);
    CV_Assert(imwrite(path, color));
}

void evaluate(const Mat& disp, const std::string& gtPath, double gtScale)
{
    Mat stored = imread(gtPath, IMREAD_UNCHANGED), gt;
    if (stored.empty()) CV_Error(Error::StsError, "cannot read the ground truth " + gtPath);
    if (stored.channels() > 1) extractChannel(stored, stored, 0);
    stored.convertTo(gt, CV_32F, stored.depth() == CV_32F ? 1.0 : 1.0 / gtScale);
    if (gt.size() != disp.size())
        CV_Error(Error::StsUnmatchedSizes, "the ground truth and the images differ in size");
    double n = 0, b1 = 0, b2 = 0, b3 = 0, d1 = 0, epe = 0;
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x)
        {
            const float g = gt.at<float>(y, x);
            if (!(g > 0) || !std::isfinite(g)) continue;  // 0 / inf = no ground truth
            const double e = std::abs(double(disp.at<float>(y, x)) - g);
            n += 1;
            b1 += e > 1;
            b2 += e > 2;
            b3 += e > 3;
            d1 += e > 3 && e > 0.05 * g;
            epe += e;
        }
    std::printf("ground truth: %.0f pixels  bad-1 %.2f%%  bad-2 %.2f%%  bad-3 %.2f%%  D1 %.2f%%  EPE %.3f px\n",
                n, 100 * b1 / n, 100 * b2 / n, 100 * b3 / n, 100 * d1 / n, epe / n);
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
    const std::string leftPath = parser.get<std::string>("@left"), rightPath = parser.get<std::string>("@right");
    const int numDisparities = parser.get<int>("max-disparity"), minDisparity = parser.get<int>("min-disparity");
    const std::string dispPath = parser.get<std::string>("disparity"), colorPath = parser.get<std::string>("color");
    const std::string gtPath = parser.get<std::string>("gt");
    const double gtScale = parser.get<double>("gt-scale");
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    try
    {
        Ptr<dt::StereoDTMatcher> matcher = dt::StereoDTMatcher::create(numDisparities, minDisparity);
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
            if (!dispPath.empty()) writeDisparity(dt::sample::outputPath(dispPath, frame), disp, minDisparity);
            if (!colorPath.empty())
                writeColor(dt::sample::outputPath(colorPath, frame), disp, minDisparity, numDisparities);
            dt::sample::writeThreeD(threeD, frame, left, disp, minDisparity);
        };
        if (videoMode)
        {
            if (!gtPath.empty()) CV_Error(Error::StsBadArg, "--gt is for a still pair, not for video input");
            dt::sample::runVideo(parser, *matcher, threeD, {dispPath, colorPath, threeD.depth, threeD.pointcloud},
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
                std::printf("  device memory held: %.1f MiB\n", matcher->getDeviceMemoryUsage() / 1048576.0);
        }

        writeOutputs(-1, left, disp);
        if (!gtPath.empty()) evaluate(disp, gtPath, gtScale);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << e.msg << "\n";
        return 1;
    }
    return 0;
}
