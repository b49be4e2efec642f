// SPDX-License-Identifier: Apache-2.0
#include "stereo_rectifier.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace cv { namespace dt { namespace sample {

void StereoRectifier::rectify(const Mat& left, const Mat& right, Mat& rectifiedLeft,
                              Mat& rectifiedRight)
{
    if (left.size() != right.size())
        CV_Error(Error::StsUnmatchedSizes, "the left and right views differ in size");
    if (left.size() != size_)
    {
        const OpenCVRectification& c = calib_;
        initUndistortRectifyMap(c.m1, c.d1, c.r1, c.p1, left.size(), CV_16SC2, leftX_, leftY_);
        initUndistortRectifyMap(c.m2, c.d2, c.r2, c.p2, left.size(), CV_16SC2, rightX_, rightY_);
        size_ = left.size();
    }
    remap(left, rectifiedLeft, leftX_, leftY_, INTER_LINEAR);
    remap(right, rectifiedRight, rightX_, rightY_, INTER_LINEAR);
}

}}}  // namespace cv::dt::sample
