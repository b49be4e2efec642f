// SPDX-License-Identifier: Apache-2.0
// stereo_rectifier: rectifies raw frames with OpenCV's calibration files, as OpenCV's
// stereo_match sample does when it is given -i intrinsics.yml -e extrinsics.yml.
#ifndef OPENCV_DT_SAMPLES_STEREO_RECTIFIER_HPP
#define OPENCV_DT_SAMPLES_STEREO_RECTIFIER_HPP

#include "stereo_calibration.hpp"

#include <opencv2/core.hpp>

namespace cv { namespace dt { namespace sample {

/** Remaps each view through cv::initUndistortRectifyMap(M, D, R, P); the maps are built for the
first frame's size and rebuilt when it changes. */
class StereoRectifier
{
public:
    explicit StereoRectifier(const OpenCVRectification& calib) : calib_(calib) {}

    /** Rectified, undistorted views (bilinear), in the frame of P1 and P2.
    @param left, right raw views of one size
    @param rectifiedLeft, rectifiedRight outputs of that size (not the inputs) */
    void rectify(const Mat& left, const Mat& right, Mat& rectifiedLeft, Mat& rectifiedRight);

private:
    OpenCVRectification calib_;
    Size size_;
    Mat leftX_, leftY_, rightX_, rightY_;
};

}}}  // namespace cv::dt::sample

#endif
