// SPDX-License-Identifier: Apache-2.0
// Stage 5: left-right check, MC-CNN interpolation, median post-filter and output conversion
// (cl/lr_check.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"
#include "ocl/tuning.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace cv { namespace dt { namespace stages {

namespace {

constexpr int kLabelOutside = 3;  // LABEL_OUTSIDE of lr_check.cl: the fill's label border

// The 16 search directions of the mismatch fill; the same float literals as the kernel.
const float kDirX[16] = { 1.0f,  0.9238795f,  0.7071068f,  0.3826834f,
                          0.0f,  -0.3826834f, -0.7071068f, -0.9238795f,
                          -1.0f, -0.9238795f, -0.7071068f, -0.3826834f,
                          0.0f,  0.3826834f,  0.7071068f,  0.9238795f };
const float kDirY[16] = { 0.0f,  0.3826834f,  0.7071068f,  0.9238795f,
                          1.0f,  0.9238795f,  0.7071068f,  0.3826834f,
                          0.0f,  -0.3826834f, -0.7071068f, -0.9238795f,
                          -1.0f, -0.9238795f, -0.7071068f, -0.3826834f };

// The output's guard: no stage gives more than the range's last disparity (subpixel offsets stay
// within it), so a larger value or NaN (weights gone wrong) is written as invalid, on both paths.
inline float validAtMost(const DisparityRange& range)
{
    return float(range.last()) + 0.5f;
}

inline void insertSorted(float* v, int& n, float val)
{
    int j = n++;
    while (j > 0 && v[j - 1] > val)
    {
        v[j] = v[j - 1];
        --j;
    }
    v[j] = val;
}

size_t* globalSize2D(Size s, size_t (&g)[2])
{
    g[0] = size_t(s.width);
    g[1] = size_t(s.height);
    return g;
}

}  // namespace

void lrCheck(const Mat& dispLeft, const Mat& dispRight, const DisparityRange& range, float maxDiff,
             Mat& labels, StageScratch<Mat>*)
{
    CV_Assert(dispLeft.type() == CV_32F && dispRight.type() == CV_32F &&
              dispLeft.size() == dispRight.size());
    const int rows = dispLeft.rows, cols = dispLeft.cols;
    const float lo = range.lowestValid();
    labels.create(dispLeft.size(), CV_8UC1);
    parallel_for_(Range(0, rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
        {
            const float* dl = dispLeft.ptr<float>(y);
            const float* dr = dispRight.ptr<float>(y);
            uchar* lab = labels.ptr<uchar>(y);
            for (int x = 0; x < cols; ++x)
            {
                uchar l = LABEL_OCCLUSION;
                if (dl[x] >= lo)
                {
                    const int xr = int(std::rint(float(x) - dl[x]));
                    if (xr >= 0 && xr < cols && dr[xr] >= lo &&
                        std::fabs(dl[x] - dr[xr]) <= maxDiff)
                        l = LABEL_CORRECT;
                    else
                        for (int k = 0; k < range.numDisparities; ++k)
                        {
                            const int d = range.minDisparity + k, xx = x - d;
                            if (xx < 0 || xx >= cols) continue;
                            if (dr[xx] >= lo && std::fabs(float(d) - dr[xx]) <= maxDiff)
                            {
                                l = LABEL_MISMATCH;
                                break;
                            }
                        }
                }
                lab[x] = l;
            }
        }
    });
}

void lrCheck(const UMat& dispLeft, const UMat& dispRight, const DisparityRange& range,
             float maxDiff, UMat& labels, StageScratch<UMat>* scratch)
{
    CV_Assert(dispLeft.type() == CV_32F && dispRight.type() == CV_32F &&
              dispLeft.size() == dispRight.size());
    labels.create(dispLeft.size(), CV_8UC1);
    // Which left pixels some right pixel makes consistent (lr_hits, one work-item per row)
    StageScratch<UMat> own;
    UMat& hits = (scratch ? *scratch : own).lrHits;
    hits.create(dispLeft.size(), CV_8UC1);
    cv::ocl::Kernel kh = ocl::getKernel("lr_check", "lr_hits");
    kh.args(cv::ocl::KernelArg::PtrReadOnly(dispRight), cv::ocl::KernelArg::PtrWriteOnly(hits),
            dispLeft.rows, dispLeft.cols, range.minDisparity, range.numDisparities, maxDiff);
    const size_t gh[1] = { size_t(dispLeft.rows) };
    ocl::launch(kh, "lr_hits", 1, gh);
    cv::ocl::Kernel k = ocl::getKernel("lr_check", "lr_check");
    k.args(cv::ocl::KernelArg::PtrReadOnly(dispLeft), cv::ocl::KernelArg::PtrReadOnly(dispRight),
           cv::ocl::KernelArg::PtrReadOnly(hits), cv::ocl::KernelArg::PtrWriteOnly(labels),
           dispLeft.rows, dispLeft.cols, range.minDisparity, maxDiff);
    size_t g[2];
    ocl::launch(k, "lr_check", 2, globalSize2D(dispLeft.size(), g));
}

namespace {

// refine_occlusions of cl/lr_check.cl, the same comparisons.
constexpr int kOcclusionEdgeMin = 16;
constexpr int kOcclusionMargin = 8;                                  // OCC_MARGIN
constexpr int kOcclusionIslandRun = 6, kOcclusionIslandColour = 24;  // OCC_ISLAND_RUN, _COLOUR
constexpr int kOcclusionPasses = 2;                                  // OCC_PASSES

int colourDiff(const uchar* p, const uchar* q, int cn)
{
    int m = 0;
    for (int c = 0; c < cn; ++c) m = std::max(m, std::abs(int(p[c]) - int(q[c])));
    return m;
}

// Whether each pixel of [b, e) is nearer in colour to the background (pixel bg) than to e.
bool nearerBackground(const uchar* im, int cn, int bg, int b, int e)
{
    for (int k = b; k < e; ++k)
        if (colourDiff(im + k * cn, im + bg * cn, cn) >= colourDiff(im + k * cn, im + e * cn, cn))
            return false;
    return true;
}

// The end of the widening of run [a, b) (b: its first correct pixel), or b when none: the last of
// the range's colour edges up to which every pixel from b is nearer the background's colour.
int occlusionEnd(const float* d, const uchar* lab, const uchar* im, int cn, int a, int b, int cols)
{
    if (a == 0 || b >= cols) return b;
    const float gap = d[b] - d[a - 1];
    if (!(gap > 1.0f)) return b;
    const int hi = std::min(cols - 1, b + int(std::ceil(gap)) + kOcclusionMargin);
    int e = b;
    for (int k = b + 1; k <= hi && lab[k] == LABEL_CORRECT; ++k)
    {
        if (colourDiff(im + k * cn, im + (k - 1) * cn, cn) < kOcclusionEdgeMin) continue;
        if (!nearerBackground(im, cn, a - 1, b, k)) break;
        e = k;
    }
    return e;
}

// occlusion_island of the kernel: the correct run [a, b) (0 < a, b < cols) of the labels `o` is
// short, beside an occlusion and of the colour of the pixels on both sides of it.
bool occlusionIsland(const uchar* o, const uchar* im, int cn, int a, int b)
{
    if (b - a >= kOcclusionIslandRun || (o[a - 1] != LABEL_OCCLUSION && o[b] != LABEL_OCCLUSION))
        return false;
    for (int k = a; k < b; ++k)
        if (colourDiff(im + k * cn, im + (a - 1) * cn, cn) >= kOcclusionIslandColour ||
            colourDiff(im + k * cn, im + b * cn, cn) >= kOcclusionIslandColour)
            return false;
    return true;
}

// One pass of the widening over a row's labels `o`, in place: it reads only the pixels after the
// run it widens, which it has not written yet, so in place is the same as from a copy.
void widenOcclusions(const float* d, const uchar* im, int cn, uchar* o, int cols)
{
    for (int x = 0; x < cols;)
    {
        if (o[x] == LABEL_CORRECT)
        {
            ++x;
            continue;
        }
        const int a = x;
        bool occluded = false;
        for (; x < cols && o[x] != LABEL_CORRECT; ++x) occluded |= o[x] == LABEL_OCCLUSION;
        const int e = occlusionEnd(d, o, im, cn, a, x, cols);
        if (occluded || e > x) std::fill(o + a, o + std::max(e, x), uchar(LABEL_OCCLUSION));
        x = std::max(e, x);
    }
}

// Makes the islands of a row's widened labels occlusions, left to right.
void fillOcclusionIslands(uchar* o, const uchar* im, int cn, int cols)
{
    for (int x = 0; x < cols;)
    {
        if (o[x] != LABEL_CORRECT)
        {
            ++x;
            continue;
        }
        const int a = x;
        while (x < cols && o[x] == LABEL_CORRECT) ++x;
        if (a > 0 && x < cols && occlusionIsland(o, im, cn, a, x))
            std::fill(o + a, o + x, uchar(LABEL_OCCLUSION));
    }
}

// The inputs of the stages that read the left image beside a disparity map and its labels
// (refineOcclusions, weightedMedianFill): an 8UC1 or 8UC3 image of the disparity's size.
void checkGuidedInputs(const char* stage, int dispType, Size dispSize, int imageType,
                       Size imageSize, int labelsType, Size labelsSize)
{
    CV_Assert(dispType == CV_32F && labelsType == CV_8UC1 && labelsSize == dispSize);
    if (imageSize != dispSize || (imageType != CV_8UC1 && imageType != CV_8UC3))
        CV_Error(Error::StsBadArg,
                 cv::format("opencv_dt: %s of a %dx%d disparity with a %dx%d image of type %d; "
                            "expected an 8UC1 or 8UC3 image of the disparity's size",
                            stage, dispSize.width, dispSize.height, imageSize.width,
                            imageSize.height, imageType));
}

}  // namespace

void refineOcclusions(const Mat& disp, const Mat& image, const Mat& labels, Mat& out)
{
    checkGuidedInputs("refineOcclusions", disp.type(), disp.size(), image.type(), image.size(),
                      labels.type(), labels.size());
    CV_Assert(out.data != labels.data);
    const int cols = disp.cols, cn = image.channels();
    out.create(labels.size(), CV_8UC1);
    parallel_for_(Range(0, disp.rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
        {
            const float* d = disp.ptr<float>(y);
            const uchar* lab = labels.ptr<uchar>(y);
            const uchar* im = image.ptr<uchar>(y);
            uchar* o = out.ptr<uchar>(y);
            std::copy(lab, lab + cols, o);
            for (int pass = 0; pass < kOcclusionPasses; ++pass)
            {
                widenOcclusions(d, im, cn, o, cols);
                fillOcclusionIslands(o, im, cn, cols);
            }
        }
    });
}

void refineOcclusions(const UMat& disp, const UMat& image, const UMat& labels, UMat& out)
{
    checkGuidedInputs("refineOcclusions", disp.type(), disp.size(), image.type(), image.size(),
                      labels.type(), labels.size());
    out.create(labels.size(), CV_8UC1);
    cv::ocl::Kernel k = ocl::getKernel("lr_check", "refine_occlusions");
    k.args(cv::ocl::KernelArg::PtrReadOnly(disp), cv::ocl::KernelArg::ReadOnlyNoSize(image),
           image.channels(), cv::ocl::KernelArg::PtrReadOnly(labels),
           cv::ocl::KernelArg::PtrWriteOnly(out), disp.rows, disp.cols);
    const size_t g[1] = { size_t(disp.rows) };
    ocl::launch(k, "refine_occlusions", 1, g);
}

namespace {

// The value of the nearest pixel labelled correct from (x, y) along (dx, dy), +inf when none.
float nearestCorrect(const Mat& disp, const Mat& labels, int x, int y, int dx, int dy)
{
    for (x += dx, y += dy; x >= 0 && y >= 0 && x < disp.cols && y < disp.rows; x += dx, y += dy)
        if (labels.at<uchar>(y, x) == LABEL_CORRECT) return disp.at<float>(y, x);
    return std::numeric_limits<float>::infinity();
}

// FILL_LINE_RUN and FILL_LINE_SLOPE of cl/lr_check.cl.
constexpr int kFillLineRun = 24;
constexpr float kFillLineSlope = 0.25f;

// edge_line of cl/lr_check.cl, the same float operations in the same order: the least-squares
// line through the kFillLineRun disparities of the row from xr on, at x, clamped to the range;
// `fallback` when one of them is not correct, the row ends first, or the line is steeper than
// kFillLineSlope.
float edgeLine(const float* d, const uchar* lab, int x, int xr, int cols, const DisparityRange& r,
               float fallback)
{
    if (xr + kFillLineRun > cols) return fallback;
    const float c = 0.5f * float(kFillLineRun - 1);
    float sum = 0.0f, moment = 0.0f;
    for (int k = 0; k < kFillLineRun; ++k)
    {
        if (lab[xr + k] != LABEL_CORRECT) return fallback;
        sum += d[xr + k];
        moment += (float(k) - c) * d[xr + k];
    }
    const float n = float(kFillLineRun);
    const float slope = moment / (n * (n * n - 1.0f) / 12.0f);
    if (!(std::fabs(slope) <= kFillLineSlope)) return fallback;
    const float v = sum / n + slope * (float(x - xr) - c);
    const float lo = float(r.minDisparity), hi = float(r.last());
    return v < lo ? lo : v > hi ? hi : v;
}

// left_edge_value of cl/lr_check.cl: for a pixel with no correct pixel to its left on the row,
// the nearer of the farther of the nearest correct pixels down-right and up-right and the
// nearest correct pixel to its right, this one continued along the row's line (edgeLine);
// false (value untouched) when none is found.
bool leftEdgeValue(const Mat& disp, const Mat& labels, const DisparityRange& range, int x, int y,
                   float& value)
{
    const uchar* lab = labels.ptr<uchar>(y);
    if (std::find(lab, lab + x, uchar(LABEL_CORRECT)) != lab + x) return false;
    const float inf = std::numeric_limits<float>::infinity();
    const int xr = int(std::find(lab + x, lab + disp.cols, uchar(LABEL_CORRECT)) - lab);
    const float right = xr < disp.cols ? disp.at<float>(y, xr) : inf;
    const float diag = std::min(nearestCorrect(disp, labels, x, y, 1, 1),
                                nearestCorrect(disp, labels, x, y, 1, -1));
    if (right < inf)
        value = diag < inf && diag > right
                    ? diag
                    : edgeLine(disp.ptr<float>(y), lab, x, xr, disp.cols, range, right);
    else if (diag < inf)
        value = diag;
    else
        return false;
    return true;
}

}  // namespace

void fillInvalid(const Mat& disp, const Mat& labels, const DisparityRange& range, Mat& out,
                 StageScratch<Mat>*)
{
    CV_Assert(disp.type() == CV_32F && labels.type() == CV_8UC1 && labels.size() == disp.size());
    CV_Assert(out.data != disp.data);
    const int rows = disp.rows, cols = disp.cols;
    out.create(disp.size(), CV_32F);
    parallel_for_(Range(0, rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
            for (int x = 0; x < cols; ++x)
            {
                const uchar l = labels.at<uchar>(y, x);
                if (l == LABEL_CORRECT)
                {
                    out.at<float>(y, x) = disp.at<float>(y, x);
                    continue;
                }
                float result = disp.at<float>(y, x);  // kept when nothing correct is found
                bool found = leftEdgeValue(disp, labels, range, x, y, result);
                if (l == LABEL_MISMATCH && !found)
                {
                    float v[16];
                    int n = 0;
                    for (int i = 0; i < 16; ++i)
                        for (int s = 1;; ++s)
                        {
                            const int xx = x + int(std::rint(kDirX[i] * float(s)));
                            const int yy = y + int(std::rint(kDirY[i] * float(s)));
                            if (xx < 0 || yy < 0 || xx >= cols || yy >= rows) break;
                            if (labels.at<uchar>(yy, xx) == LABEL_CORRECT)
                            {
                                insertSorted(v, n, disp.at<float>(yy, xx));
                                break;
                            }
                        }
                    if (n > 0)
                    {
                        result = v[(n - 1) / 2];
                        found = true;
                    }
                }
                const uchar* lab = labels.ptr<uchar>(y);
                for (int xx = x - 1; xx >= 0 && !found; --xx)
                    if (lab[xx] == LABEL_CORRECT)
                    {
                        result = disp.at<float>(y, xx);
                        found = true;
                    }
                for (int xx = x + 1; xx < cols && !found; ++xx)
                    if (lab[xx] == LABEL_CORRECT)
                    {
                        result = disp.at<float>(y, xx);
                        found = true;
                    }
                out.at<float>(y, x) = result;
            }
    });
}

void fillInvalid(const UMat& disp, const UMat& labels, const DisparityRange& range, UMat& out,
                 StageScratch<UMat>* scratch)
{
    CV_Assert(disp.type() == CV_32F && labels.type() == CV_8UC1 && labels.size() == disp.size());
    out.create(disp.size(), CV_32F);
    StageScratch<UMat> own;
    StageScratch<UMat>& buf = scratch ? *scratch : own;
    // The labels with a one-pixel border that stops every walk (LABEL_OUTSIDE in lr_check.cl)
    // and the walks' offsets (fill_steps).
    // The border never changes: written when the buffer is new (copyMakeBorder would allocate
    // a host Mat for its value every call); the interior is this frame's labels.
    UMat& bordered = buf.fillLabels;
    const Size bsize(labels.cols + 2, labels.rows + 2);
    const bool fresh = bordered.size() != bsize || bordered.type() != CV_8UC1;
    bordered.create(bsize, CV_8UC1);
    if (fresh) bordered.setTo(Scalar::all(kLabelOutside));
    labels.copyTo(bordered(Rect(1, 1, labels.cols, labels.rows)));
    CV_Assert(bordered.isContinuous());
    const int maxR = disp.rows + disp.cols + 1, lstride = int(bordered.step);
    UMat& steps = buf.fillSteps;
    UMat& lsteps = buf.fillLineSteps;
    steps.create(16, maxR, CV_32SC2);
    lsteps.create(16, maxR, CV_32S);
    cv::ocl::Kernel ks = ocl::getKernel("lr_check", "fill_steps");
    ks.args(cv::ocl::KernelArg::PtrWriteOnly(steps), cv::ocl::KernelArg::PtrWriteOnly(lsteps), maxR,
            lstride);
    const size_t gs[2] = { size_t(maxR), 16 };
    ocl::launch(ks, "fill_steps", 2, gs);
    // The nearest correct pixel along the 8 lattice directions, by scans of the rows, columns
    // and diagonals (fill_scan_rows, fill_scan_lines): steps in 16 bits.
    if (disp.rows >= 65536 || disp.cols >= 65536)
        CV_Error(Error::StsOutOfRange,
                 cv::format("opencv_dt: fill of a %dx%d disparity map; expected fewer than 65536 "
                            "rows and columns",
                            disp.cols, disp.rows));
    UMat& dist = buf.fillDist;
    dist.create(8 * disp.rows, disp.cols, CV_16U);
    cv::ocl::Kernel kr = ocl::getKernel("lr_check", "fill_scan_rows");
    kr.args(cv::ocl::KernelArg::PtrReadOnly(bordered), lstride,
            cv::ocl::KernelArg::PtrWriteOnly(dist), disp.rows, disp.cols);
    const size_t gr[1] = { size_t(disp.rows) };
    ocl::launch(kr, "fill_scan_rows", 1, gr);
    cv::ocl::Kernel kl = ocl::getKernel("lr_check", "fill_scan_lines");
    kl.args(cv::ocl::KernelArg::PtrReadOnly(bordered), lstride,
            cv::ocl::KernelArg::PtrWriteOnly(dist), disp.rows, disp.cols);
    const size_t gl[2] = { size_t((disp.rows + disp.cols - 1 + 15) / 16), 3 };
    ocl::launch(kl, "fill_scan_lines", 2, gl);
    cv::ocl::Kernel k = ocl::getKernel("lr_check", "fill");
    k.args(cv::ocl::KernelArg::PtrReadOnly(disp), cv::ocl::KernelArg::PtrReadOnly(bordered),
           lstride, cv::ocl::KernelArg::PtrReadOnly(dist), cv::ocl::KernelArg::PtrWriteOnly(out),
           cv::ocl::KernelArg::PtrReadOnly(steps), cv::ocl::KernelArg::PtrReadOnly(lsteps), maxR,
           float(range.minDisparity), float(range.last()), disp.rows, disp.cols);
    size_t g[2];
    ocl::launch(k, "fill", 2, globalSize2D(disp.size(), g));
}

namespace {

// weighted_median_fill of cl/lr_check.cl: its window, histogram size and weights.
constexpr int kWmfTaps = 9;      // WMF_TAPS: the window's rows and columns of samples
constexpr int kWmfRadius2 = 16;  // WMF_RADIUS2: the samples kept, kx^2 + ky^2 <= it (49)
constexpr int kWmfStep = 5;      // pixels between two samples: the disc reaches 20 px out
constexpr int kWmfBins = 64;     // WMF_BINS
constexpr float kWmfSigmaSpace = 60.0f, kWmfSigmaColour = 10.0f;

}  // namespace

// exp(-m / sigma_c) as 2^-t with t = m log2(e) / sigma_c: 2^-floor(t) from the exponent bits
// times a polynomial for 2^-frac(t); wmf_colour_weight of the kernel's vector path, the same float
// operations, so that it computes the values of wmfWeights' table without a lookup per lane.
float wmfColourWeight(int m)
{
    static_assert(kWmfSigmaColour == 10.0f, "the kernel's constant 0.14426950f is log2(e) / 10");
    const float t = float(m) * 0.14426950f;
    const int k = int(t);
    const float f = t - float(k);
    float q = 0.0068591f * f - 0.0532567f;
    q = q * f + 0.2394617f;
    q = q * f - 0.6930609f;
    q = q * f + 1.0f;
    const int32_t bits = (127 - k) << 23;  // 2^-k
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return q * scale;
}

namespace {

// The weights as one table (row 0: exp(-r^2 / sigma_s^2) for the samples' r^2 = step^2 k,
// k = 0..2 (taps / 2)^2; row 1: wmfColourWeight for the largest channel difference c = 0..255),
// computed once on the host in float so that both paths multiply the same values.
const Mat& wmfWeights()
{
    static const Mat table = [] {
        const int h = kWmfTaps / 2;
        Mat t(2, std::max(2 * h * h + 1, 256), CV_32F, Scalar(0));
        for (int k = 0; k <= 2 * h * h; ++k)
            t.at<float>(0, k) =
                std::exp(-float(k * kWmfStep * kWmfStep) / (kWmfSigmaSpace * kWmfSigmaSpace));
        for (int c = 0; c < 256; ++c) t.at<float>(1, c) = wmfColourWeight(c);
        return t;
    }();
    return table;
}

// The weighted median at (x, y) of the window's samples (wmfWeights: distance and colour
// difference to the pixel), or the pixel's own value when the window holds no disparity; the
// same loops and float operations as weighted_median_fill of the kernel.
float weightedMedianAt(const Mat& disp, const Mat& image, float lowest, int x, int y)
{
    const float* ws = wmfWeights().ptr<float>(0);
    const float* wc = wmfWeights().ptr<float>(1);
    const int cn = image.channels(), h = kWmfTaps / 2;
    const uchar* p = image.ptr<uchar>(y) + x * cn;
    float value[kWmfTaps * kWmfTaps], weight[kWmfTaps * kWmfTaps];
    int n = 0;
    float total = 0.0f, lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int ky = -h; ky <= h; ++ky)
    {
        const int yy = y + ky * kWmfStep;
        if (yy < 0 || yy >= disp.rows) continue;
        for (int kx = -h; kx <= h; ++kx)
        {
            const int xx = x + kx * kWmfStep;
            if (kx * kx + ky * ky > kWmfRadius2 || xx < 0 || xx >= disp.cols) continue;
            const float v = disp.at<float>(yy, xx);
            if (!(v >= lowest)) continue;
            const float w =
                ws[ky * ky + kx * kx] * wc[colourDiff(p, image.ptr<uchar>(yy) + xx * cn, cn)];
            value[n] = v;
            weight[n++] = w;
            total += w;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    if (!(total > 0.0f)) return disp.at<float>(y, x);
    // bins of a power-of-two width, so that (v - lo) * inv is exact
    float width = 1.0f, inv = 1.0f;
    while (hi - lo + 1.0f > float(kWmfBins) * width)
    {
        width *= 2.0f;
        inv *= 0.5f;
    }
    float hist[kWmfBins] = {};
    for (int i = 0; i < n; ++i)
        hist[std::min(kWmfBins - 1, int((value[i] - lo) * inv + 0.5f))] += weight[i];
    const float mid = 0.5f * total;
    float below = 0.0f;
    int b = 0;
    for (; b < kWmfBins - 1 && below + hist[b] < mid; ++b) below += hist[b];
    const float frac = hist[b] > 0.0f ? (mid - below) / hist[b] : 0.5f;
    const float v = lo + width * (float(b) - 0.5f + frac);
    return v < lo ? lo : v > hi ? hi : v;
}

}  // namespace

void weightedMedianFill(const Mat& filled, const Mat& labels, const Mat& image,
                        const DisparityRange& range, Mat& out, StageScratch<Mat>*)
{
    checkGuidedInputs("weightedMedianFill", filled.type(), filled.size(), image.type(),
                      image.size(), labels.type(), labels.size());
    CV_Assert(out.data != filled.data);
    out.create(filled.size(), CV_32F);
    const float lowest = range.lowestValid();
    parallel_for_(Range(0, filled.rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
            for (int x = 0; x < filled.cols; ++x)
                out.at<float>(y, x) = labels.at<uchar>(y, x) == LABEL_CORRECT
                                          ? filled.at<float>(y, x)
                                          : weightedMedianAt(filled, image, lowest, x, y);
    });
}

void weightedMedianFill(const UMat& filled, const UMat& labels, const UMat& image,
                        const DisparityRange& range, UMat& out, StageScratch<UMat>* scratch)
{
    checkGuidedInputs("weightedMedianFill", filled.type(), filled.size(), image.type(),
                      image.size(), labels.type(), labels.size());
    out.create(filled.size(), CV_32F);
    StageScratch<UMat> own;
    UMat& weights = (scratch ? *scratch : own).wmfWeights;
    if (weights.empty()) wmfWeights().copyTo(weights);
    // PIX_VEC pixels of a row per work-item (the device's tuning, see ocl/tuning.hpp).
    const int pixVec = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k = ocl::getKernel(
        "lr_check", "weighted_median_fill",
        ocl::define("WMF_CN", image.channels()) + ocl::define("PIX_VEC", pixVec) +
            ocl::define("WMF_TAPS", kWmfTaps) + ocl::define("WMF_RADIUS2", kWmfRadius2) +
            ocl::define("WMF_BINS", kWmfBins));
    k.args(cv::ocl::KernelArg::PtrReadOnly(filled), cv::ocl::KernelArg::PtrReadOnly(labels),
           cv::ocl::KernelArg::ReadOnlyNoSize(image), cv::ocl::KernelArg::PtrReadOnly(weights),
           int(weights.step / sizeof(float)), cv::ocl::KernelArg::PtrWriteOnly(out), kWmfStep,
           range.lowestValid(), filled.rows, filled.cols);
    size_t g[2] = { size_t((filled.cols + pixVec - 1) / pixVec), size_t(filled.rows) };
    ocl::launch(k, "weighted_median_fill", 2, g);
}

void medianFilter(const Mat& disp, int ksize, const DisparityRange& range, Mat& out)
{
    CV_Assert(disp.type() == CV_32F && (ksize == 3 || ksize == 5));
    CV_Assert(out.data != disp.data);
    const int R = ksize / 2, rows = disp.rows, cols = disp.cols;
    const float lo = range.lowestValid();
    out.create(disp.size(), CV_32F);
    parallel_for_(Range(0, rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
            for (int x = 0; x < cols; ++x)
            {
                const float c = disp.at<float>(y, x);
                if (c < lo)
                {
                    out.at<float>(y, x) = c;
                    continue;
                }
                float v[25];
                int n = 0;
                for (int yy = std::max(0, y - R); yy <= std::min(rows - 1, y + R); ++yy)
                    for (int xx = std::max(0, x - R); xx <= std::min(cols - 1, x + R); ++xx)
                    {
                        const float val = disp.at<float>(yy, xx);
                        if (val >= lo) insertSorted(v, n, val);
                    }
                out.at<float>(y, x) = v[(n - 1) / 2];
            }
    });
}

void medianFilter(const UMat& disp, int ksize, const DisparityRange& range, UMat& out)
{
    CV_Assert(disp.type() == CV_32F && (ksize == 3 || ksize == 5));
    out.create(disp.size(), CV_32F);
    // PIX_VEC pixels of a row per work-item (the device's tuning, see ocl/tuning.hpp).
    const int pixVec = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k = ocl::getKernel(
        "lr_check", "median", ocl::define("MEDIAN_R", ksize / 2) + ocl::define("PIX_VEC", pixVec));
    k.args(cv::ocl::KernelArg::PtrReadOnly(disp), cv::ocl::KernelArg::PtrWriteOnly(out), disp.rows,
           disp.cols, range.minDisparity);
    size_t g[2] = { size_t((disp.cols + pixVec - 1) / pixVec), size_t(disp.rows) };
    ocl::launch(k, "median", 2, g);
}

namespace {

// The sign of toOutput's values and its invalid disparity (pixels).
float outputSign(bool negate)
{
    return negate ? -1.0f : 1.0f;
}
int outputInvalid(const DisparityRange& range, bool negate)
{
    return negate ? -(range.minDisparity + range.numDisparities) : range.minDisparity - 1;
}

}  // namespace

void toOutput(const Mat& disp, const DisparityRange& range, Mat& out, bool negate)
{
    CV_Assert(disp.type() == CV_32F && out.size() == disp.size() &&
              (out.type() == CV_16S || out.type() == CV_32F));
    const float lo = range.lowestValid(), hi = validAtMost(range), sign = outputSign(negate);
    const int invalid = outputInvalid(range, negate);
    for (int y = 0; y < disp.rows; ++y)
    {
        const float* d = disp.ptr<float>(y);
        if (out.type() == CV_16S)
        {
            short* o = out.ptr<short>(y);
            for (int x = 0; x < disp.cols; ++x)
                o[x] = !(d[x] >= lo && d[x] <= hi)
                           ? short(invalid * 16)
                           : saturate_cast<short>(std::nearbyint(sign * d[x] * 16.0f));
        }
        else
        {
            float* o = out.ptr<float>(y);
            for (int x = 0; x < disp.cols; ++x)
                o[x] = !(d[x] >= lo && d[x] <= hi) ? float(invalid) : sign * d[x];
        }
    }
}

void toOutput(const UMat& disp, const DisparityRange& range, UMat& out, bool negate)
{
    CV_Assert(disp.type() == CV_32F && out.size() == disp.size() &&
              (out.type() == CV_16S || out.type() == CV_32F));
    const char* name = out.type() == CV_16S ? "to_disp16s" : "to_disp32f";
    cv::ocl::Kernel k = ocl::getKernel("lr_check", name);
    k.args(cv::ocl::KernelArg::PtrReadOnly(disp), cv::ocl::KernelArg::WriteOnlyNoSize(out),
           disp.rows, disp.cols, range.minDisparity, range.last(), outputSign(negate),
           outputInvalid(range, negate));
    size_t g[2];
    ocl::launch(k, name, 2, globalSize2D(disp.size(), g));
}

}}}  // namespace cv::dt::stages
