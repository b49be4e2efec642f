// SPDX-License-Identifier: Apache-2.0
#include "error_regions.hpp"

#include "metrics.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace cv { namespace dt { namespace eval {

Mat borderFrameMask(Size size, int width)
{
    CV_Assert(width >= 0);
    Mat m(size, CV_8UC1, Scalar(255));
    const Rect inner(width, width, size.width - 2 * width, size.height - 2 * width);
    if (inner.width > 0 && inner.height > 0) m(inner).setTo(0);
    return m;
}

Mat borderSideMask(Size size, int width, BorderSide side)
{
    CV_Assert(width >= 0);
    Mat m(size, CV_8UC1, Scalar(0));
    const int w = std::min(width, side <= BORDER_BOTTOM ? size.height : size.width);
    const Rect band = side == BORDER_TOP      ? Rect(0, 0, size.width, w)
                      : side == BORDER_BOTTOM ? Rect(0, size.height - w, size.width, w)
                      : side == BORDER_LEFT   ? Rect(0, 0, w, size.height)
                                              : Rect(size.width - w, 0, w, size.height);
    if (!band.empty()) m(band).setTo(255);
    return m;
}

const char* borderSideRegion(BorderSide side)
{
    static const char* names[] = { "border top", "border bottom", "border left", "border right" };
    CV_Assert(side >= BORDER_TOP && side <= BORDER_RIGHT);
    return names[side];
}

Mat unmatchableMask(const Mat& gt)
{
    CV_Assert(gt.type() == CV_32FC1);
    Mat m(gt.size(), CV_8UC1, Scalar(0));
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x)
        {
            const float g = gt.at<float>(y, x);
            if (hasGT(g) && float(x) < g) m.at<uchar>(y, x) = 255;
        }
    return m;
}

Mat croppedFrameMask(const Mat& gtCrop, int frame, int side)
{
    CV_Assert(gtCrop.type() == CV_32FC1 && frame >= 0 && side >= -1 && side <= BORDER_RIGHT);
    const Size size = gtCrop.size();
    const Mat band =
        side < 0 ? borderFrameMask(size, frame) : borderSideMask(size, frame, BorderSide(side));
    return band & gtMask(gtCrop) & (unmatchableMask(gtCrop) == 0);
}

Mat occlusionFromRightGT(const Mat& gt, const Mat& gtRight, float tolerance)
{
    CV_Assert(gt.type() == CV_32FC1 && gtRight.type() == CV_32FC1 && gt.size() == gtRight.size());
    Mat m(gt.size(), CV_8UC1, Scalar(0));
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x)
        {
            const float g = gt.at<float>(y, x);
            if (!hasGT(g) || float(x) < g) continue;
            const int xr = std::min(gt.cols - 1, int(std::lround(x - g)));
            const float r = gtRight.at<float>(y, xr);
            if (hasGT(r) && std::fabs(r - g) > tolerance) m.at<uchar>(y, x) = 255;
        }
    return m;
}

Mat texturelessMask(const Mat& image, int window, double threshold)
{
    CV_Assert(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3));
    CV_Assert(window >= 1 && window % 2 == 1);
    Mat gray = image, gx;
    if (image.channels() == 3) cvtColor(image, gray, COLOR_BGR2GRAY);
    Sobel(gray, gx, CV_32F, 1, 0, 1, 0.5, 0, BORDER_REPLICATE);  // ksize 1: (I(x+1) - I(x-1)) / 2
    boxFilter(gx.mul(gx), gx, CV_32F, Size(window, window), Point(-1, -1), true, BORDER_REPLICATE);
    return gx < threshold;
}

Mat sceneOcclusion(const SceneData& d, std::string& source)
{
    if (!d.occ.empty())
    {
        source = "mask";
        return d.occ;
    }
    if (!d.gtRight.empty())
    {
        source = "lr-gt";
        return occlusionFromRightGT(d.gt, d.gtRight);
    }
    if (!d.noc.empty())
    {
        source = "noc-mask";
        return gtMask(d.gt) & (d.noc == 0);
    }
    source = "none";
    return Mat();
}

std::vector<ErrorRegion> errorRegions(const Mat& gt, const Mat& occluded, const Mat& leftImage,
                                      int frame)
{
    CV_Assert(gt.type() == CV_32FC1 && leftImage.size() == gt.size());
    CV_Assert(occluded.empty() || (occluded.type() == CV_8UC1 && occluded.size() == gt.size()));
    const Mat unmatchable = unmatchableMask(gt), matchable = unmatchable == 0;
    const Mat border = borderFrameMask(gt.size(), frame);
    std::vector<ErrorRegion> out;
    out.push_back({ "interior", matchable & (border == 0) });
    out.push_back({ "border", matchable & border });
    out.push_back({ "unmatchable", unmatchable });
    if (!occluded.empty()) out.push_back({ "occluded", matchable & (occluded != 0) });
    out.push_back({ "textureless", matchable & texturelessMask(leftImage) });
    for (BorderSide side : { BORDER_TOP, BORDER_BOTTOM, BORDER_LEFT, BORDER_RIGHT })
        out.push_back(
            { borderSideRegion(side), matchable & borderSideMask(gt.size(), frame, side) });
    return out;
}

}}}  // namespace cv::dt::eval
