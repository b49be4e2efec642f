// SPDX-License-Identifier: Apache-2.0
// stereo_calibration: reads the calibration of a rectified stereo pair into one struct, from the
// files that come with KITTI, Middlebury 2014 and OpenCV's stereo_calib/stereo_match samples.
#ifndef OPENCV_DT_SAMPLES_STEREO_CALIBRATION_HPP
#define OPENCV_DT_SAMPLES_STEREO_CALIBRATION_HPP

#include <opencv2/core.hpp>

#include <string>

namespace cv { namespace dt { namespace sample {

/** What reprojecting a left-view disparity d = x_left - x_right needs: Z = focal * baseline /
(d + doffs), X = (x - cx) * Z / focal, Y = (y - cy) * Z / focal, in the left rectified camera's
frame (x right, y down, z forward). */
struct StereoCalibration
{
    double focal = 0;          //!< focal length of the rectified cameras, pixels
    double cx = 0, cy = 0;     //!< principal point of the left camera, pixels
    double doffs = 0;          //!< cx of the right camera minus cx of the left, pixels
    double baseline = 0;       //!< distance between the camera centres, in the file's unit
    double metresPerUnit = 0;  //!< the file's length unit in metres; 0 = unknown (OpenCV files)
    std::string format;        //!< "kitti", "kitti-raw", "middlebury2014" or "opencv"
};

/** Reads a calibration file, finding its format from its content: KITTI raw
calib_cam_to_cam.txt (P_rect_02:, P_rect_03:, metres), KITTI odometry/object/stereo calib.txt
(P2:, P3:, metres), Middlebury 2014 calib.txt (cam0=, cam1=, doffs=, baseline=, millimetres), or
an OpenCV FileStorage file (.yml, .yaml, .xml, .json) with P1 and P2 or Q as written by
cv::stereoRectify (the unit of T, unknown). The KITTI files describe colour cameras 2 (left) and
3 (right). Throws cv::Exception naming the file, the line or key and what is expected. */
StereoCalibration readCalibration(const std::string& path);

/** What rectifying raw images takes, from OpenCV's stereo_calib/stereo_match files. */
struct OpenCVRectification
{
    Mat m1, d1, m2, d2;  //!< intrinsics.yml: camera matrices and distortion coefficients (CV_64F)
    Mat r1, r2, p1, p2;  //!< extrinsics.yml: rectifying rotations and rectified projections
};

/** Reads M1, D1, M2, D2 from the intrinsics and R1, R2, P1, P2 from the extrinsics (as
cv::stereoRectify writes them in OpenCV's stereo_calib sample). Throws cv::Exception naming the
file, the key and what is expected. */
OpenCVRectification readOpenCVRectification(const std::string& intrinsicsPath,
                                            const std::string& extrinsicsPath);

/** The calibration the sample's flags name: either calibPath or extrinsicsPath (an OpenCV file),
read by readCalibration; intrinsicsPath is only checked to come with extrinsicsPath; unit ("m", "cm", "mm"),
when not empty, sets the baseline's unit (overriding the format's). Throws cv::Exception on a
contradictory combination (both, or -i without -e) and on any parse error. */
StereoCalibration loadCalibration(const std::string& calibPath, const std::string& intrinsicsPath,
                                  const std::string& extrinsicsPath, const std::string& unit);

/** Parses a length unit ("m", "cm", "mm") into metres; throws on anything else. */
double parseLengthUnit(const std::string& unit);

/** The 4x4 reprojection matrix of cv::reprojectImageTo3D for this calibration (that of
cv::stereoRectify: [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 1/B doffs/B]). */
Matx44d reprojectionMatrix(const StereoCalibration& calib);

}}}  // namespace cv::dt::sample

#endif
