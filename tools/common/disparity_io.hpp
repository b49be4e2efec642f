// SPDX-License-Identifier: Apache-2.0
// Disparity files for the sample and the evaluation tool (one reader for both): PFM read and
// write, and ground truth loading in pixels.
#ifndef OPENCV_DT_TOOLS_DISPARITY_IO_HPP
#define OPENCV_DT_TOOLS_DISPARITY_IO_HPP

#include <opencv2/core.hpp>

#include <string>

namespace cv { namespace dt { namespace eval {

/** Reads a PFM (grayscale "Pf"; colour "PF" keeps channel 0) as CV_32FC1, top row first. The
scale field's sign gives the byte order (< 0: little-endian); its magnitude is ignored, as the
stereo benchmarks' tools do (cv::imread would divide by it). Throws a cv::Exception naming the
file when it is missing, not a PFM or truncated. */
Mat readPFM(const std::string& path);

/** Writes a CV_32FC1 map as a little-endian grayscale PFM (scale -1, bottom row first); throws
a cv::Exception naming the file when it cannot be written. */
void writePFM(const std::string& path, const Mat& map);

/** Reads a GT disparity file as CV_32F pixels (stored / scale; stored 0 stays 0 = no GT).
`format`: "pfm" (readPFM), else any image cv::imread reads (channel 0). Throws a cv::Exception
when the file cannot be read or holds no pixel with ground truth (finite and > 0). */
Mat readDisparityGT(const std::string& path, const std::string& format, double scale);

/** "pfm" for a .pfm path, else "png" (any image cv::imread reads). */
std::string gtFormatOf(const std::string& path);

}}}  // namespace cv::dt::eval

#endif
