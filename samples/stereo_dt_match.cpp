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
#include "frame_loop.hpp"
#include "stereo_geometry.hpp"
#include "stereo_rectifier.hpp"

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
    "{pointcloud    |       | write the 3D points as a binary PLY (x, y, z float in metres, left camera frame; red, green, blue uchar), pixels without a disparity left out; needs --calib}"
    "{depth         |       | write the depth as a 16-bit PNG in millimetres (0 = no depth, clipped at 65535); needs --calib}"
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

/** The files written for each pair; in video mode each path is a pattern with one %d. */
struct Outputs
{
    std::string disparity, color, depth, pointcloud;
    dt::sample::StereoCalibration calib;  //!< read when depth or pointcloud is asked for
    int minDisparity = 0, numDisparities = 0;
};

Outputs readOutputs(const CommandLineParser& parser, int minDisparity, int numDisparities)
{
    Outputs o{parser.get<std::string>("disparity"), parser.get<std::string>("color"),
              parser.get<std::string>("depth"), parser.get<std::string>("pointcloud"), {},
              minDisparity, numDisparities};
    const std::string calib = parser.get<std::string>("calib"), e = parser.get<std::string>("e");
    if (calib.empty() && e.empty() && !parser.has("i"))
    {
        if (!o.depth.empty() || !o.pointcloud.empty())
            CV_Error(Error::StsBadArg, "--depth and --pointcloud need the calibration: --calib=FILE or -e=extrinsics.yml");
        return o;
    }
    o.calib = dt::sample::loadCalibration(calib, parser.get<std::string>("i"), e, parser.get<std::string>("calib-unit"));
    std::printf("calibration: %s, focal %.2f px, principal point (%.2f, %.2f), doffs %.3f px, baseline %.6g%s\n",
                o.calib.format.c_str(), o.calib.focal, o.calib.cx, o.calib.cy, o.calib.doffs, o.calib.baseline,
                o.calib.metresPerUnit > 0 ? cv::format(" (%.6g m)", o.calib.baseline * o.calib.metresPerUnit).c_str()
                                          : " (unit unknown)");
    return o;
}

/** With -i (and -e), the raw views are rectified as OpenCV's stereo_match sample does. */
Ptr<dt::sample::StereoRectifier> readRectifier(const CommandLineParser& parser)
{
    const std::string i = parser.get<std::string>("i"), e = parser.get<std::string>("e");
    if (i.empty()) return Ptr<dt::sample::StereoRectifier>();
    std::printf("rectifying the views with %s and %s (M1, D1, R1, P1 / M2, D2, R2, P2)\n", i.c_str(), e.c_str());
    return makePtr<dt::sample::StereoRectifier>(dt::sample::readOpenCVRectification(i, e));
}

/** frame < 0: a still pair, the paths as given; else the frame's paths from the patterns. */
void writeOutputs(const Outputs& o, int frame, const Mat& left, const Mat& disp)
{
    auto path = [frame](const std::string& p) { return frame < 0 ? p : dt::sample::formatFramePath(p, frame); };
    if (!o.disparity.empty()) writeDisparity(path(o.disparity), disp, o.minDisparity);
    if (!o.color.empty()) writeColor(path(o.color), disp, o.minDisparity, o.numDisparities);
    if (o.depth.empty() && o.pointcloud.empty()) return;
    const Mat points = dt::sample::reprojectDisparity(disp, o.calib, o.minDisparity);
    if (!o.depth.empty() && !imwrite(path(o.depth), dt::sample::depthMillimetres(points)))
        CV_Error(Error::StsError, "cannot write " + path(o.depth));
    if (!o.pointcloud.empty()) dt::sample::writePointCloud(path(o.pointcloud), points, left);
    if (frame < 0)
        std::printf("3D: %d points of %d pixels\n", dt::sample::countPoints(points), int(points.total()));
}

/** Video mode: one matcher for every frame; prints the frame rates. */
int runVideo(const CommandLineParser& parser, dt::StereoDTMatcher& matcher, const Outputs& o,
             const Ptr<dt::sample::StereoRectifier>& rectifier)
{
    const std::string video = parser.get<std::string>("video");
    const std::string l = parser.get<std::string>("@left"), r = parser.get<std::string>("@right");
    if (!video.empty() && !l.empty())
        CV_Error(Error::StsBadArg, "give either --video=FILE or LEFT RIGHT, not both");
    if (video.empty() && !(dt::sample::isFramePattern(l) && dt::sample::isFramePattern(r)))
        CV_Error(Error::StsBadArg, "two image sequences must both be patterns with one %d (left_%06d.png right_%06d.png)");
    for (const std::string* p : {&o.disparity, &o.color, &o.depth, &o.pointcloud})
        if (!p->empty()) dt::sample::formatFramePath(*p, 0);  // throws on a path that is not a pattern
    dt::sample::FrameSource source = video.empty() ? dt::sample::FrameSource::sequences(l, r)
                                                   : dt::sample::FrameSource::sideBySide(video);
    std::printf("input: %s\n", source.description().c_str());
    Mat_<float> disp;
    Mat rectLeft, rectRight;
    const dt::sample::FrameTimes times = dt::sample::runFrames(
        source, parser.get<int>("max-frames"),
        [&](const Mat& left, const Mat& right) {
            if (rectifier) rectifier->rectify(left, right, rectLeft, rectRight);
            matcher.compute(rectifier ? rectLeft : left, rectifier ? rectRight : right, disp);
        },
        [&](int index, const Mat& left) { writeOutputs(o, index, rectifier ? rectLeft : left, disp); });
    std::printf("device: %s\n", matcher.getDeviceInfo().c_str());
    dt::sample::printFrameTimes(times);
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    CommandLineParser parser(argc, argv, kKeys);
    parser.about("Dense stereo with cv::dt::StereoDTMatcher (domain-transform cost aggregation)");
    const bool videoMode = parser.has("video") || dt::sample::isFramePattern(parser.get<std::string>("@left"));
    if (parser.has("help") || (argc < 3 && !videoMode))
    {
        parser.printMessage();
        return argc < 3 && !parser.has("help") ? 1 : 0;
    }
    const std::string leftPath = parser.get<std::string>("@left"), rightPath = parser.get<std::string>("@right");
    const int numDisparities = parser.get<int>("max-disparity"), minDisparity = parser.get<int>("min-disparity");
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
        const Outputs outputs = readOutputs(parser, minDisparity, numDisparities);
        const Ptr<dt::sample::StereoRectifier> rectifier = readRectifier(parser);
        if (videoMode)
        {
            if (!gtPath.empty()) CV_Error(Error::StsBadArg, "--gt is for a still pair, not for video input");
            return runVideo(parser, *matcher, outputs, rectifier);
        }
        Mat left = imread(leftPath, IMREAD_COLOR), right = imread(rightPath, IMREAD_COLOR);
        if (left.empty() || right.empty())
        {
            std::cerr << "cannot read " << (left.empty() ? leftPath : rightPath) << "\n";
            return 1;
        }
        if (rectifier)
        {
            Mat rectLeft, rectRight;
            rectifier->rectify(left, right, rectLeft, rectRight);
            left = rectLeft;
            right = rectRight;
        }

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

        writeOutputs(outputs, -1, left, disp);
        if (!gtPath.empty()) evaluate(disp, gtPath, gtScale);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << e.msg << "\n";
        return 1;
    }
    return 0;
}
