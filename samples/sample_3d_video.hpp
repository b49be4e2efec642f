// SPDX-License-Identifier: Apache-2.0
// sample_3d_video: what stereo_dt_match's 3D flags (--calib, -i/-e, --calib-unit, --depth,
// --pointcloud) and video flags (--video, image sequences, --max-frames) ask for, apart from its
// command line proper.
#ifndef OPENCV_DT_SAMPLES_SAMPLE_3D_VIDEO_HPP
#define OPENCV_DT_SAMPLES_SAMPLE_3D_VIDEO_HPP

#include "stereo_calibration.hpp"
#include "stereo_rectifier.hpp"

#include <opencv_dt/opencv_dt.hpp>

#include <opencv2/core/utility.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cv { namespace dt { namespace sample {

/** The 3D outputs and the calibration they need. */
struct ThreeDOptions
{
    std::string depth, pointcloud;   //!< output paths (patterns with one %d in video mode)
    StereoCalibration calib;         //!< read when --calib or -e is given
    Ptr<StereoRectifier> rectifier;  //!< with -i: the raw views are rectified first
};

/** Reads the calibration flags (printing what was read); throws if --depth or --pointcloud is
asked for without a calibration, and on any calibration error. */
ThreeDOptions readThreeDOptions(const CommandLineParser& parser);

/** The path of the output `path` for a frame: as given for a still pair (frame < 0), else the
pattern's file for that frame. */
std::string outputPath(const std::string& path, int frame);

/** Rectifies the pair in place when -i was given. */
void rectifyIfAsked(const ThreeDOptions& options, Mat& left, Mat& right);

/** Writes the depth and point cloud of one frame (frame < 0: a still pair, whose point count is
printed). */
void writeThreeD(const ThreeDOptions& options, int frame, const Mat& left, const Mat& disparity,
                 int minDisparity);

/** True when the flags ask for video mode: --video, or LEFT and RIGHT given as patterns. */
bool isVideoMode(const CommandLineParser& parser);

/** Video mode: one matcher for every frame of --video or of the two sequences; write(frame,
left, disparity) writes a frame's outputs (the rectified left with -i). Throws if any of
outputPatterns is not a pattern with one %d. Prints the frame rates. */
void runVideo(const CommandLineParser& parser, StereoDTMatcher& matcher,
              const ThreeDOptions& options, const std::vector<std::string>& outputPatterns,
              const std::function<void(int, const Mat&, const Mat&)>& write);

}}}  // namespace cv::dt::sample

#endif
