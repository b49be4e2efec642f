// SPDX-License-Identifier: Apache-2.0
// stereo_geometry: a left-view disparity map to 3D points, depth in millimetres and a coloured
// PLY point cloud, through a StereoCalibration.
#ifndef OPENCV_DT_SAMPLES_STEREO_GEOMETRY_HPP
#define OPENCV_DT_SAMPLES_STEREO_GEOMETRY_HPP

#include "stereo_calibration.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace cv { namespace dt { namespace sample {

/** 3D points of a left-view disparity map, in metres, in the left rectified camera's frame.
@param disparity CV_32F disparities in pixels (the matcher's fixed-type output)
@param calib the pair's calibration; its unit must be known (metresPerUnit > 0)
@param minDisparity the matcher's smallest disparity: values below minDisparity - 0.5 (the
       matcher writes minDisparity - 1) have no disparity
@return CV_32FC3 (X, Y, Z); NaN where there is no point: no disparity, a non-finite one, or
        d + doffs <= 0 (at or beyond infinity) */
Mat reprojectDisparity(const Mat& disparity, const StereoCalibration& calib, int minDisparity);

/** Depth in millimetres from reprojectDisparity's points.
@return CV_16U, round(Z * 1000), 0 where there is no point, 65535 for depths beyond 65.535 m */
Mat depthMillimetres(const Mat& points);

/** Number of points that are not NaN (the vertices writePointCloud writes). */
int countPoints(const Mat& points);

/** Writes the points that are not NaN, coloured by the image, as a binary little-endian PLY
(x, y, z float in metres; red, green, blue uchar), through cv::viz::writeCloud.
@param path output file, ending in .ply
@param points reprojectDisparity's output
@param image the left image, CV_8UC3 (BGR) or CV_8UC1, of the points' size */
void writePointCloud(const std::string& path, const Mat& points, const Mat& image);

}}}  // namespace cv::dt::sample

#endif
