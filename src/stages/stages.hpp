// SPDX-License-Identifier: Apache-2.0
// The stages of the pipeline. Each has two overloads with one contract: on Mats the plain
// C++ reference, on UMats the OpenCL kernel (enqueued on the current OpenCL
// context's queue, no host synchronisation). Tests run any stage alone and compare the two.
//
// Cost volume layout, everywhere: CV_32F, continuous, `rows = h`, `cols = w * D`; the cell of
// pixel (x, y) and disparity d = minDisparity + k is element (y, x * D + k). Disparity innermost.
// Disparity maps are CV_32F in pixels; a value below minDisparity - 0.5 means "no disparity"
// (the stages write exactly minDisparity - 1).
#ifndef OPENCV_DT_STAGES_HPP
#define OPENCV_DT_STAGES_HPP

#include <opencv2/core.hpp>

namespace cv { namespace dt { namespace stages {

struct DisparityRange
{
    int minDisparity = 0;
    int numDisparities = 1;
    float invalid() const { return float(minDisparity - 1); }
    /** The range's last disparity. */
    int last() const { return minDisparity + numDisparities - 1; }
    /** The least value that is a disparity: anything below (or NaN) means "no disparity". */
    float lowestValid() const { return float(minDisparity) - 0.5f; }
};

/** The stages' intermediate maps, kept by a caller across frames (the pipeline's Buffers), so
that a frame of an unchanged size allocates nothing; a stage given none allocates its own (on the
device from OpenCV's buffer pool). */
template <class M> struct StageScratch
{
    M edgeTable;          //!< edgeWeights on UMats: exp(-(a + b s)) for every channel sum s
    M diffHor, diffVert;  //!< edgeWeights on Mats: channelDifferences
    M lrHits;             //!< lrCheck on UMats: lr_hits
    M fillLabels, fillSteps, fillLineSteps, fillDist;  //!< fillInvalid on UMats: the bordered
                                                       //!< labels, fill_steps, the scans' steps
    M occlusionLabels;  //!< the pipeline's labels after refineOcclusions, for the fill
    M wmfWeights;       //!< weightedMedianFill on UMats: its weight tables, uploaded once
    M smoothLabels;     //!< occlusionLabels with the low-confidence pixels (lowConfidenceLabels)
};

// ---- stage 1: grayscale, census, cost volume (cl/cost_volume.cl) --------------------------
/** 8UC3 (BGR) -> 8UC1 with OpenCV's fixed-point BT.601 weights; 8UC1 is copied. */
void grayscale(const Mat& src, Mat& gray);
void grayscale(const UMat& src, UMat& gray);

/** Census transform of an 8UC1 image over a `window` x `window` square (odd, 3..7):
CV_64FC1-sized cells holding a 64-bit descriptor (stored as CV_32SC2). Bits in row-major window
order, centre skipped, set when the neighbour is darker; the window is clamped at the border. */
void census(const Mat& gray, int window, Mat& bits);
void census(const UMat& gray, int window, UMat& bits);

/** alpha * SAD/(255*channels) + (1 - alpha) * hamming/(window^2 - 1) for every pixel of `left`
and every d of the range. Cells whose match x - d is outside the right image take the cost of
the nearest column whose match is inside (x clamped to [d, w-1+d]). */
void costVolume(const Mat& left, const Mat& right, const Mat& censusLeft, const Mat& censusRight,
                int window, const DisparityRange& range, float alpha, Mat& volume);
void costVolume(const UMat& left, const UMat& right, const UMat& censusLeft,
                const UMat& censusRight, int window, const DisparityRange& range, float alpha,
                UMat& volume);

// ---- stage 2: edge weights (cl/edge_weights.cl) --------------------------------------------
/** Classical weights in [0,1], CV_32F, the size of `img` (8UC1/8UC3). W_hor(x,y) links (x-1,y)
and (x,y); W_vert(x,y) links (x,y-1) and (x,y); 0 where that neighbour does not exist. */
/** The classical weights' W = exp(-(a + b * sum_c |dI_c|)): a = sqrt(2)/sigma_s, b = sqrt(2)/sigma_c
(also the coefficients of a prior model's weights, cnn::priorWeights). */
void edgeWeightCoefficients(float sigmaSpatial, float sigmaColor, float& a, float& b);
/** The sigmas edgeWeightCoefficients accepts (the matcher's setters and a prior model's file
check them): a and b stay finite, normal floats, and W is never exp(inf * 0). */
constexpr double kMinSigma = 1e-6, kMaxSigma = 1e6;
void edgeWeights(const Mat& img, float sigmaSpatial, float sigmaColor, Mat& wHor, Mat& wVert,
                 StageScratch<Mat>* scratch = nullptr);
/** The sums of channel differences the edge weights are made of (8UC1 or 8UC3 `img`; CV_32S):
hor(x, y) = sum_c |I_c(x, y) - I_c(x-1, y)|, vert(x, y) = sum_c |I_c(x, y) - I_c(x, y-1)|, and -1
where that neighbour is missing (x = 0, y = 0). */
void channelDifferences(const Mat& img, Mat& hor, Mat& vert);
void edgeWeights(const UMat& img, float sigmaSpatial, float sigmaColor, UMat& wHor, UMat& wVert,
                 StageScratch<UMat>* scratch = nullptr);

// ---- stage 3: domain transform (cl/domain_transform.cl) ------------------------------------
/** In place: `iterations` times left-right, right-left, top-bottom, bottom-top. */
void domainTransform(Mat& volume, const Mat& wHor, const Mat& wVert, int numDisparities,
                     int iterations);
void domainTransform(UMat& volume, const UMat& wHor, const UMat& wVert, int numDisparities,
                     int iterations);

// ---- stage 4: winner-takes-all (cl/wta.cl) -------------------------------------------------
/** Disparity (CV_32F, h x w) of minimum cost among d with 0 <= x - d <= w - 1 (ties: smallest
d), refined by a parabola through the neighbouring costs when `subpixel`. With `peakRatio`, also
each pixel's peakRatio(winner's cost, runnerUpCost) (CV_32F, 0 where no disparity): the
confidence of the choice (CONFIDENCE in cl/wta.cl). */
void wta(const Mat& volume, Size size, const DisparityRange& range, bool subpixel, Mat& disp,
         Mat* peakRatio = nullptr);
void wta(const UMat& volume, Size size, const DisparityRange& range, bool subpixel, UMat& disp,
         UMat* peakRatio = nullptr);
/** 1 - c1/c2 for the winner's cost c1 <= the runner-up's c2, in [0, 1]; 0 when c2 is +inf (no
runner-up) or 0 (flat costs). peak_ratio of cl/matching_cost.h. */
float peakRatio(float c1, float c2);
/** The runner-up of a winner-takes-all over costs c[k0..k1] won by `best`: the smallest cost at
least two disparities from it (its neighbours belong to the winner's own minimum); +inf if none. */
float runnerUpCost(const float* c, int k0, int k1, int best);

// ---- stage 5: left-right check, fill, median, output (cl/lr_check.cl) ----------------------
enum Label
{
    LABEL_CORRECT = 0,
    LABEL_MISMATCH = 1,
    LABEL_OCCLUSION = 2
};

/** Labels (8UC1) per MC-CNN: correct when |dL(x) - dR(x - dL(x))| <= maxDiff (subpixel values
as they are); mismatch when another disparity of the range would be
consistent; occlusion otherwise (or no disparity). */
void lrCheck(const Mat& dispLeft, const Mat& dispRight, const DisparityRange& range, float maxDiff,
             Mat& labels, StageScratch<Mat>* scratch = nullptr);
void lrCheck(const UMat& dispLeft, const UMat& dispRight, const DisparityRange& range,
             float maxDiff, UMat& labels, StageScratch<UMat>* scratch = nullptr);

/** Widens the occlusions the check found to the object's edge (see cl/lr_check.cl,
refine_occlusions): on a row, where a run of pixels not labelled correct has a nearer (larger)
disparity on its right than on its left, the correct pixels after it become occlusions up to the
last colour edge of `image` (8UC1 or 8UC3, the left view) within the disparity step and 8 more
pixels (the aggregation's fattening) before which their colour is nearer the background's than
the edge's; a run that holds an occlusion or was widened becomes all occlusion, so that the fill
gives it the background. Then islands, runs of fewer than 6 correct pixels beside an occlusion
with the colour of both sides, become occlusion too; both steps run twice. `disp`: the left
disparity lrCheck saw. */
void refineOcclusions(const Mat& disp, const Mat& image, const Mat& labels, Mat& out);
void refineOcclusions(const UMat& disp, const UMat& image, const UMat& labels, UMat& out);

/** MC-CNN interpolation of the pixels not labelled correct (see cl/lr_check.cl); a pixel for
which no correct pixel is found keeps its own value. `range`: the values the left edge's
extrapolation along a row's line is clamped to. */
void fillInvalid(const Mat& disp, const Mat& labels, const DisparityRange& range, Mat& out,
                 StageScratch<Mat>* scratch = nullptr);
void fillInvalid(const UMat& disp, const UMat& labels, const DisparityRange& range, UMat& out,
                 StageScratch<UMat>* scratch = nullptr);

/** The pixels not labelled correct (after fillInvalid) replaced by the weighted median of the
disparities of the samples 5 pixels apart in a disc of radius 20 pixels (49 samples), each
weighted by its distance and its colour difference to the pixel in `image` (8UC1 or 8UC3, the
disparity's size), as Rhemann et al. 2011 smooth their filled pixels: the fill's streaks take
the disparity of the surface of the pixel's colour. */
void weightedMedianFill(const Mat& filled, const Mat& labels, const Mat& image,
                        const DisparityRange& range, Mat& out,
                        StageScratch<Mat>* scratch = nullptr);
void weightedMedianFill(const UMat& filled, const UMat& labels, const UMat& image,
                        const DisparityRange& range, UMat& out,
                        StageScratch<UMat>* scratch = nullptr);

/** weightedMedianFill's colour weight exp(-m / 10) of a largest channel difference m (0..255),
computed in plain float operations (relative error below 7e-6) so that the kernel's vector path
computes the same values as the C++ reference's table. */
float wmfColourWeight(int m);

/** Median of the valid values in a ksize x ksize window (ksize 3 or 5). */
void medianFilter(const Mat& disp, int ksize, const DisparityRange& range, Mat& out);
void medianFilter(const UMat& disp, int ksize, const DisparityRange& range, UMat& out);

/** Float disparities -> CV_16S (x16, round half to even) or CV_32F, invalid as
(minDisparity - 1) * 16 or minDisparity - 1. `out` must already have the size and type (it may
be a ROI). `negate`: the right view's disparities (of `range`) in the convention of OpenCV's
right matchers (ximgproc::createRightMatcher: range [-(min + num - 1), -min]): -d, invalid as
-(minDisparity + numDisparities) (* 16). */
void toOutput(const Mat& disp, const DisparityRange& range, Mat& out, bool negate = false);
void toOutput(const UMat& disp, const DisparityRange& range, UMat& out, bool negate = false);

/** `labels` (8UC1, lrCheck's values) with the pixels labelled correct whose `peakRatio` (CV_32F,
wta()'s) is below `minConfidence` relabelled LABEL_MISMATCH (cl/confidence.cl): what the fill's
weighted median reads when it also smooths the low-confidence pixels that passed the check. */
void lowConfidenceLabels(const Mat& labels, const Mat& peakRatio, float minConfidence, Mat& out);
void lowConfidenceLabels(const UMat& labels, const UMat& peakRatio, float minConfidence, UMat& out);

/** The confidence map (CV_32F in [0, 1], cl/confidence.cl): `peakRatio` (wta()'s) where `disp`
has a disparity and, with `labels` (lrCheck's), the pixel is LABEL_CORRECT; 0 elsewhere. */
void confidence(const Mat& peakRatio, const Mat* labels, const Mat& disp,
                const DisparityRange& range, Mat& conf);
void confidence(const UMat& peakRatio, const UMat* labels, const UMat& disp,
                const DisparityRange& range, UMat& conf);

}}}  // namespace cv::dt::stages

#endif
