// SPDX-License-Identifier: Apache-2.0
#include "stereo_geometry.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/viz.hpp>

#include <cmath>
#include <fstream>

namespace cv { namespace dt { namespace sample {

Mat reprojectDisparity(const Mat& disparity, const StereoCalibration& calib, int minDisparity)
{
    CV_CheckTypeEQ(disparity.type(), CV_32FC1, "the disparity must be CV_32F pixels");
    if (!(calib.metresPerUnit > 0))
        CV_Error(Error::StsBadArg,
                 "the calibration's length unit is unknown (OpenCV files store T in the "
                 "units of the calibration pattern): give it with --calib-unit=m|cm|mm");
    if (!(calib.focal > 0) || !(calib.baseline > 0))
        CV_Error(Error::StsBadArg, "the calibration needs a positive focal length and baseline");
    Mat points;
    reprojectImageTo3D(disparity, points, Mat(Matx44d(reprojectionMatrix(calib))), false, CV_32F);
    points *= calib.metresPerUnit;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float lowest = float(minDisparity) - 0.5f;
    for (int y = 0; y < disparity.rows; ++y)
        for (int x = 0; x < disparity.cols; ++x)
        {
            const float d = disparity.at<float>(y, x);
            Vec3f& p = points.at<Vec3f>(y, x);
            // d + doffs > 0 is the same as W > 0, which also keeps Z finite and positive.
            if (!std::isfinite(d) || d < lowest || !(d + calib.doffs > 0) || !std::isfinite(p[2]))
                p = Vec3f(nan, nan, nan);
        }
    return points;
}

Mat depthMillimetres(const Mat& points)
{
    CV_CheckTypeEQ(points.type(), CV_32FC3, "expected reprojectDisparity's points");
    Mat depth(points.size(), CV_16UC1);
    for (int y = 0; y < points.rows; ++y)
        for (int x = 0; x < points.cols; ++x)
        {
            const float z = points.at<Vec3f>(y, x)[2];
            depth.at<ushort>(y, x) =
                std::isfinite(z) && z > 0 ? saturate_cast<ushort>(double(z) * 1000.0) : 0;
        }
    return depth;
}

int countPoints(const Mat& points)
{
    CV_CheckTypeEQ(points.type(), CV_32FC3, "expected reprojectDisparity's points");
    int n = 0;
    for (int y = 0; y < points.rows; ++y)
        for (int x = 0; x < points.cols; ++x) n += std::isfinite(points.at<Vec3f>(y, x)[2]);
    return n;
}

void writePointCloud(const std::string& path, const Mat& points, const Mat& image)
{
    CV_CheckTypeEQ(points.type(), CV_32FC3, "expected reprojectDisparity's points");
    if (image.size() != points.size() || image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3))
        CV_Error(Error::StsBadArg,
                 "the point cloud's colours must be an 8-bit image of the disparity's size");
    if (path.size() < 5 || path.compare(path.size() - 4, 4, ".ply") != 0)
        CV_Error(Error::StsBadArg, "the point cloud file must end in .ply: " + path);
    // VTK's writer only logs a failure to open its file: check that it can be written first.
    if (!std::ofstream(path, std::ios::binary)) CV_Error(Error::StsError, "cannot write " + path);
    Mat bgr = image;
    if (image.channels() == 1) cvtColor(image, bgr, COLOR_GRAY2BGR);
    // writeCloud leaves out NaN points and writes the colours as RGB.
    viz::writeCloud(path, points, bgr, noArray(), true);
}

}}}  // namespace cv::dt::sample
