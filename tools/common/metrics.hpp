// SPDX-License-Identifier: Apache-2.0
// opencv_dt evaluation: disparity error metrics (header-only, OpenCV core + imgproc).
//
// Conventions used by every function here:
// - A disparity map is CV_32FC1 in pixels. A pixel WITHOUT a value is non-finite (NaN or +-inf).
//   toFloatDisparity() converts a matcher's CV_16S (x16) / CV_32F output into this form.
// - Ground truth is CV_32FC1 in pixels; a pixel has GT when it is finite and > 0 (every bundled
//   benchmark stores 0 for "unknown"; a true disparity of 0 cannot be told apart in 8-bit GT).
// - A mask is empty (= every pixel) or CV_8UC1; pixels != 0 are evaluated.
#ifndef OPENCV_DT_EVAL_METRICS_HPP
#define OPENCV_DT_EVAL_METRICS_HPP

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace cv { namespace dt { namespace eval {

/** How pixels the method left without a disparity enter the error counts. */
enum InvalidPolicy
{
    INVALID_AS_ERROR = 0,  //!< an invalid pixel counts as bad for every threshold and for D1;
                           //!< EPE is then the mean over the valid predicted pixels only
    INVALID_FILLED = 1     //!< invalid pixels are filled first with fillInvalidKitti()
};

/** Error statistics over the evaluated pixels (GT present and inside the mask).
All percentages are of `count`. */
struct ErrorStats
{
    int64_t count = 0;      //!< evaluated pixels (GT present, in mask)
    int64_t validPred = 0;  //!< of those, pixels with a (non-filled) predicted disparity
    double bad1 = 0, bad2 = 0, bad3 = 0;  //!< % with |d - gt| > 1, 2, 3 px
    double d1 = 0;       //!< KITTI D1: % with |d - gt| > 3 px AND |d - gt| > 0.05 * gt
    double epe = 0;      //!< mean |d - gt| in px (see InvalidPolicy)
    double density = 0;  //!< 100 * validPred / count (before any filling)
};

/** Pixel has ground truth: finite and > 0. */
inline bool hasGT(float g)
{
    return std::isfinite(g) && g > 0.f;
}

/** The pixels with ground truth (hasGT) as a CV_8UC1 mask, 255 = has GT. */
inline Mat gtMask(const Mat& gt)
{
    CV_Assert(gt.type() == CV_32FC1);
    Mat m(gt.size(), CV_8UC1);
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x) m.at<uchar>(y, x) = hasGT(gt.at<float>(y, x)) ? 255 : 0;
    return m;
}

/** True when |err| is a KITTI D1 outlier for true disparity gt (> 3 px and > 5 % of gt). */
inline bool isD1Outlier(float err, float gt)
{
    const float a = std::fabs(err);
    return a > 3.f && a > 0.05f * std::fabs(gt);
}

/** Converts a matcher output into the CV_32F convention above.
@param disp CV_16SC1 (disparity * 16, like StereoBM/StereoSGBM/StereoDTMatcher) or CV_32FC1 (px)
@param minDisparity the matcher's minDisparity: values < minDisparity (OpenCV writes
       (minDisparity - 1) * 16 for "no disparity") become NaN. */
inline Mat toFloatDisparity(const Mat& disp, int minDisparity = 0)
{
    CV_Assert(disp.channels() == 1 && (disp.depth() == CV_16S || disp.depth() == CV_32F));
    Mat f;
    disp.convertTo(f, CV_32F, disp.depth() == CV_16S ? 1.0 / 16.0 : 1.0);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int y = 0; y < f.rows; ++y)
    {
        float* p = f.ptr<float>(y);
        for (int x = 0; x < f.cols; ++x)
            if (!(p[x] >= float(minDisparity))) p[x] = nan;  // also catches NaN
    }
    return f;
}

/** KITTI devkit style background interpolation (interpolateBackground): on every row, each run
of invalid pixels between two valid pixels takes the smaller of the two (the background);
runs touching the left or right border take the nearest valid value on the row. A row without
any valid pixel becomes 0. Returns a map where every pixel is finite; `disp` is not modified. */
inline Mat fillInvalidKitti(const Mat& disp)
{
    CV_Assert(disp.type() == CV_32FC1);
    Mat out = disp.clone();
    for (int y = 0; y < out.rows; ++y)
    {
        float* p = out.ptr<float>(y);
        const int w = out.cols;
        int lastValid = -1;  // index of the last valid pixel seen
        for (int x = 0; x < w; ++x)
        {
            if (!std::isfinite(p[x])) continue;
            if (x - lastValid > 1)
            {
                // Invalid run (lastValid, x): bounded by p[lastValid] (if any) and p[x].
                const float v = lastValid >= 0 ? std::min(p[lastValid], p[x]) : p[x];
                for (int k = lastValid + 1; k < x; ++k) p[k] = v;
            }
            lastValid = x;
        }
        const float tail = lastValid >= 0 ? p[lastValid] : 0.f;
        for (int k = lastValid + 1; k < w; ++k) p[k] = tail;
    }
    return out;
}

/** Error statistics of `pred` against `gt` over pixels with GT inside `mask`.
@param pred CV_32FC1 prediction (non-finite = no disparity)
@param gt CV_32FC1 ground truth (see hasGT), same size
@param mask empty or CV_8UC1 of the same size (!= 0 = evaluated)
@param policy how invalid predicted pixels count (InvalidPolicy)
density is always measured on `pred` as given (before filling). A count of 0 gives all zeros. */
inline ErrorStats computeErrorStats(const Mat& pred, const Mat& gt, const Mat& mask = Mat(),
                                    InvalidPolicy policy = INVALID_AS_ERROR)
{
    CV_Assert(pred.type() == CV_32FC1 && gt.type() == CV_32FC1 && pred.size() == gt.size());
    CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == gt.size()));
    const Mat filled = policy == INVALID_FILLED ? fillInvalidKitti(pred) : Mat();
    ErrorStats s;
    int64_t b1 = 0, b2 = 0, b3 = 0, d1 = 0, epeCount = 0;
    double epeSum = 0;
    for (int y = 0; y < gt.rows; ++y)
    {
        const float* g = gt.ptr<float>(y);
        const float* p = pred.ptr<float>(y);
        const float* f = filled.empty() ? nullptr : filled.ptr<float>(y);
        const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
        for (int x = 0; x < gt.cols; ++x)
        {
            if (!hasGT(g[x]) || (m && !m[x])) continue;
            ++s.count;
            const bool valid = std::isfinite(p[x]);
            if (valid) ++s.validPred;
            float d = p[x];
            if (!valid)
            {
                if (!f)  // INVALID_AS_ERROR
                {
                    ++b1;
                    ++b2;
                    ++b3;
                    ++d1;
                    continue;
                }
                d = f[x];
            }
            const float e = std::fabs(d - g[x]);
            b1 += e > 1.f;
            b2 += e > 2.f;
            b3 += e > 3.f;
            d1 += isD1Outlier(e, g[x]);
            epeSum += e;
            ++epeCount;
        }
    }
    if (s.count == 0) return s;
    const double k = 100.0 / double(s.count);
    s.bad1 = b1 * k;
    s.bad2 = b2 * k;
    s.bad3 = b3 * k;
    s.d1 = d1 * k;
    s.epe = epeCount ? epeSum / double(epeCount) : 0.0;
    s.density = s.validPred * k;
    return s;
}

/** Colourized disparity (BGR, COLORMAP_JET) with disparities in [0, maxDisp]; pixels without a
disparity are black. maxDisp <= 0: the map's own maximum. */
inline Mat colorizeDisparity(const Mat& disp, float maxDisp = 0.f)
{
    CV_Assert(disp.type() == CV_32FC1);
    if (maxDisp <= 0.f)
        for (int y = 0; y < disp.rows; ++y)
            for (int x = 0; x < disp.cols; ++x)
            {
                const float v = disp.at<float>(y, x);
                if (std::isfinite(v)) maxDisp = std::max(maxDisp, v);
            }
    maxDisp = std::max(maxDisp, 1.f);
    Mat u8(disp.size(), CV_8UC1), color;
    for (int y = 0; y < disp.rows; ++y)
        for (int x = 0; x < disp.cols; ++x)
        {
            const float v = disp.at<float>(y, x);
            u8.at<uchar>(y, x) = std::isfinite(v) ? saturate_cast<uchar>(v * 255.f / maxDisp) : 0;
        }
    applyColorMap(u8, color, COLORMAP_JET);
    for (int y = 0; y < disp.rows; ++y)
        for (int x = 0; x < disp.cols; ++x)
            if (!std::isfinite(disp.at<float>(y, x))) color.at<Vec3b>(y, x) = Vec3b(0, 0, 0);
    return color;
}

/** KITTI devkit error image (disp_image errorImage): colour by min(err / 3, err / (0.05 * gt))
on the devkit's log scale, blue (small) to red (large); pixels without GT are black; pixels
outside `nocMask` (when given: occluded ones) are darkened to half. `pred` non-finite pixels
are filled with fillInvalidKitti() first, like the devkit. Returns BGR. */
inline Mat kittiErrorImage(const Mat& pred, const Mat& gt, const Mat& nocMask = Mat())
{
    CV_Assert(pred.type() == CV_32FC1 && gt.type() == CV_32FC1 && pred.size() == gt.size());
    static const float LC[10][5] = {
        { 0.f, 0.0625f, 49, 54, 149 },    { 0.0625f, 0.125f, 69, 117, 180 },
        { 0.125f, 0.25f, 116, 173, 209 }, { 0.25f, 0.5f, 171, 217, 233 },
        { 0.5f, 1.f, 224, 243, 248 },     { 1.f, 2.f, 254, 224, 144 },
        { 2.f, 4.f, 253, 174, 97 },       { 4.f, 8.f, 244, 109, 67 },
        { 8.f, 16.f, 215, 48, 39 },       { 16.f, 1e9f, 165, 0, 38 }
    };  // {lo, hi, R, G, B}
    const Mat f = fillInvalidKitti(pred);
    Mat img(gt.size(), CV_8UC3, Scalar::all(0));
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x)
        {
            const float g = gt.at<float>(y, x);
            if (!hasGT(g)) continue;
            const float e = std::fabs(f.at<float>(y, x) - g);
            const float n = std::min(e / 3.f, e / (0.05f * g));
            for (const auto& c : LC)
                if (n >= c[0] && n < c[1])
                {
                    float k = (!nocMask.empty() && !nocMask.at<uchar>(y, x)) ? 0.5f : 1.f;
                    img.at<Vec3b>(y, x) =
                        Vec3b(saturate_cast<uchar>(c[4] * k), saturate_cast<uchar>(c[3] * k),
                              saturate_cast<uchar>(c[2] * k));
                    break;
                }
        }
    return img;
}

}}}  // namespace cv::dt::eval

#endif
