// SPDX-License-Identifier: Apache-2.0
#include "sample_3d_video.hpp"

#include "cli.hpp"
#include "frame_loop.hpp"
#include "stereo_geometry.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <limits>

namespace cv { namespace dt { namespace sample {

ThreeDOptions readThreeDOptions(const CommandLineParser& parser)
{
    ThreeDOptions o;
    o.depth = parser.get<std::string>("depth");
    o.pointcloud = parser.get<std::string>("pointcloud");
    const std::string calib = parser.get<std::string>("calib"), i = parser.get<std::string>("i"),
                      e = parser.get<std::string>("e");
    if (calib.empty() && e.empty() && i.empty())
    {
        if (!o.depth.empty() || !o.pointcloud.empty())
            CV_Error(
                Error::StsBadArg,
                "--depth and --pointcloud need the calibration: --calib=FILE or -e=extrinsics.yml");
        return o;
    }
    o.calib = loadCalibration(calib, i, e, parser.get<std::string>("calib-unit"));
    std::printf("calibration: %s, focal %.2f px, principal point (%.2f, %.2f), doffs %.3f px, "
                "baseline %.6g%s\n",
                o.calib.format.c_str(), o.calib.focal, o.calib.cx, o.calib.cy, o.calib.doffs,
                o.calib.baseline,
                o.calib.metresPerUnit > 0
                    ? format(" (%.6g m)", o.calib.baseline * o.calib.metresPerUnit).c_str()
                    : " (unit unknown)");
    if (!i.empty())
    {
        std::printf("rectifying the views with %s and %s (M1, D1, R1, P1 / M2, D2, R2, P2)\n",
                    i.c_str(), e.c_str());
        o.rectifier = makePtr<StereoRectifier>(readOpenCVRectification(i, e));
    }
    return o;
}

std::string outputPath(const std::string& path, int frame)
{
    return frame < 0 ? path : formatFramePath(path, frame);
}

void rectifyIfAsked(const ThreeDOptions& options, Mat& left, Mat& right)
{
    if (!options.rectifier) return;
    Mat rectLeft, rectRight;  // remap() cannot work in place
    options.rectifier->rectify(left, right, rectLeft, rectRight);
    left = rectLeft;
    right = rectRight;
}

void writeThreeD(const ThreeDOptions& o, int frame, const Mat& left, const Mat& disparity,
                 int minDisparity)
{
    if (o.depth.empty() && o.pointcloud.empty()) return;
    const Mat points = reprojectDisparity(disparity, o.calib, minDisparity);
    if (!o.depth.empty() && !imwrite(outputPath(o.depth, frame), depthMillimetres(points)))
        CV_Error(Error::StsError, "cannot write " + outputPath(o.depth, frame));
    if (!o.pointcloud.empty()) writePointCloud(outputPath(o.pointcloud, frame), points, left);
    if (frame < 0)
        std::printf("3D: %d points of %d pixels\n", countPoints(points), int(points.total()));
}

bool isVideoMode(const CommandLineParser& parser)
{
    return parser.has("video") || isFramePattern(parser.get<std::string>("@left"));
}

void runVideo(const CommandLineParser& parser, StereoDTMatcher& matcher,
              const ThreeDOptions& options, const std::vector<std::string>& outputPatterns,
              const std::function<void(int, const Mat&, const Mat&)>& write)
{
    const std::string video = parser.get<std::string>("video");
    const std::string l = parser.get<std::string>("@left"), r = parser.get<std::string>("@right");
    if (!video.empty() && !l.empty())
        CV_Error(Error::StsBadArg, "give either --video=FILE or LEFT RIGHT, not both");
    if (video.empty() && !(isFramePattern(l) && isFramePattern(r)))
        CV_Error(
            Error::StsBadArg,
            "two image sequences must both be patterns with one %d (left_%06d.png right_%06d.png)");
    const int maxFrames =
        cli::intFlag(parser, "max-frames", 0, std::numeric_limits<int>::max());  // 0 = all
    for (const std::string& p : outputPatterns)
        if (!p.empty()) formatFramePath(p, 0);  // throws on a path that is not a pattern
    FrameSource source =
        video.empty() ? FrameSource::sequences(l, r) : FrameSource::sideBySide(video);
    std::printf("input: %s\n", source.description().c_str());
    Mat_<float> disparity;
    Mat rectLeft, rectRight;
    const Ptr<StereoRectifier>& rectifier = options.rectifier;
    const FrameTimes times = runFrames(
        source, maxFrames,
        [&](const Mat& left, const Mat& right) {
            if (rectifier) rectifier->rectify(left, right, rectLeft, rectRight);
            matcher.compute(rectifier ? rectLeft : left, rectifier ? rectRight : right, disparity);
        },
        [&](int index, const Mat& left) { write(index, rectifier ? rectLeft : left, disparity); });
    std::printf("device: %s\n", matcher.getDeviceInfo().c_str());
    printFrameTimes(times);
}

}}}  // namespace cv::dt::sample
