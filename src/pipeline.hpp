// SPDX-License-Identifier: Apache-2.0
// One frame through the stages, written once for both paths: with Mat buffers it is the C++
// reference, with UMat buffers every stage is an OpenCL kernel on the current context's queue
// (the stages are overloaded on Mat/UMat, see stages/stages.hpp). No host synchronisation and,
// when the size does not change, no allocation: every intermediate lives in `Buffers`.
#ifndef OPENCV_DT_PIPELINE_HPP
#define OPENCV_DT_PIPELINE_HPP

#include "stages/edge_cnn.hpp"
#include "stages/fused.hpp"
#include "stages/stages.hpp"

#include <functional>
#include <type_traits>
#include <utility>
#include <vector>

namespace cv { namespace dt {

// Filled from the matcher's parameters (StereoDTMatcherImpl::pipelineParams()).
struct PipelineParams
{
    stages::DisparityRange range;
    int censusWindow;
    float alpha;
    float sigmaSpatial, sigmaColor;
    int dtIterations;
    bool subpixel;
    bool lrCheck;               // check + fill
    bool fillSmoothing = true;  // the fill's weighted median (with lrCheck)
    // With fillSmoothing: the pixels that pass the check with a peak ratio below this are
    // smoothed by the weighted median too (stages::lowConfidenceLabels); 0: off.
    float fillSmoothingConfidence = 0.0f;
    float maxDiff;
    int medianSize;  // 0 = off, 3 or 5
    // Cost volume, DT and WTA in the fused kernels (stages/fused.hpp); false: the simple ones,
    // kept as the reference the fused kernels are tested against. The Mat path is the same.
    bool fused = true;
    // The left view's WTA also keeps its peak ratio and the frame ends with the confidence map
    // (Buffers::confidence; stages::confidence).
    bool confidence = false;
    const EdgeCnn* cnn = nullptr;  // learned edge weights, or null for the classical ones
    // Called after each stage with its name and whether it runs once per view (profiling);
    // null: run the stages back to back.
    std::function<void(const char* stage, bool perView)> mark;
};

inline void markStage(const PipelineParams& p, const char* name, bool perView = true)
{
    if (p.mark) p.mark(name, perView);
}

template <class M> struct Buffers
{
    M grayA, grayB, censusA, censusB, volume, wHor, wVert;  // per view, reused by both views
    M wHorRight, wVertRight;        // the right view's CNN weights, computed with the left view's
    M censusFlip;                   // the right view's census, mirrored
    stages::FusedScratch<M> fused;  // likewise (p.fused)
    M flipA, flipB, dispView, dispLeft, dispRight, labels, filled, smoothed, median;
    M peakRatio, confidence;          // p.confidence: the left view's WTA peak ratio, the final map
    stages::StageScratch<M> scratch;  // the stages' intermediate maps

    /** Every buffer above, for counting the memory held (getDeviceMemoryUsage): a new buffer
    belongs in this list too. */
    std::vector<const M*> all() const
    {
        return { &grayA,
                 &grayB,
                 &censusA,
                 &censusB,
                 &volume,
                 &wHor,
                 &wVert,
                 &wHorRight,
                 &wVertRight,
                 &fused.volume,
                 &fused.packedLeft,
                 &fused.packedRight,
                 &censusFlip,
                 &flipA,
                 &flipB,
                 &dispView,
                 &dispLeft,
                 &dispRight,
                 &labels,
                 &filled,
                 &smoothed,
                 &median,
                 &peakRatio,
                 &confidence,
                 &scratch.edgeTable,
                 &scratch.diffHor,
                 &scratch.diffVert,
                 &scratch.lrHits,
                 &scratch.fillLabels,
                 &scratch.fillSteps,
                 &scratch.fillLineSteps,
                 &scratch.fillDist,
                 &scratch.occlusionLabels,
                 &scratch.wmfWeights,
                 &scratch.smoothLabels };
    }
};

/** Where viewDisparity takes the view's edge weights from. */
enum class ViewWeights
{
    COMPUTE,  //!< computed for this view (classical, or the CNN on this view alone): wHor, wVert
    PAIR,     //!< the CNN on this view and `pairImage` as one batch: wHor, wVert and, for the
              //!< other view, wHorRight, wVertRight
    COMPUTED  //!< wHorRight, wVertRight, from the other view's PAIR call
};

/** Whether the mirrored view reuses the previous view's packed images (the fused kernels on the
device, stages::costAggregateWtaMirrored): then it needs no flipped census nor flip(left). */
template <class M> bool reusesPackedViews(const PipelineParams& p)
{
    return p.fused && std::is_same<M, UMat>::value;
}

/** Whether the fill's weighted median also smooths the pixels that passed the check with a low
peak ratio (setFillSmoothingConfidence). */
inline bool smoothsLowConfidence(const PipelineParams& p)
{
    return p.lrCheck && p.fillSmoothing && p.fillSmoothingConfidence > 0.0f;
}

/** Whether the left view's WTA keeps its peak ratio: for the confidence map, or for the fill's
weighted median of the low-confidence pixels. */
inline bool keepsPeakRatio(const PipelineParams& p)
{
    return p.confidence || smoothsLowConfidence(p);
}

/** Disparity of reference image `a` against `b` (stages 1-4). `mirrored`: (a, b) is the
mirrored pair of the previous call's (b, a), whose census (and, see reusesPackedViews, packed
views) are still in `buf`; `b` is then not read when reusesPackedViews. */
template <class M>
void viewDisparity(const M& a, const M& b, const PipelineParams& p, Buffers<M>& buf, M& disp,
                   bool mirrored = false, ViewWeights weights = ViewWeights::COMPUTE,
                   const M* pairImage = nullptr)
{
    const bool reusePacked = mirrored && reusesPackedViews<M>(p);
    M* peakRatio = keepsPeakRatio(p) && !mirrored ? &buf.peakRatio : nullptr;  // the left view's
    if (mirrored && !reusePacked)
    {
        // Mirroring an image permutes the bits of every census descriptor alike (dx -> -dx), and
        // the costs only use Hamming distances between two descriptors: the previous view's
        // census, mirrored, give exactly the costs of census(flip(.)), for two flips.
        cv::flip(buf.censusB, buf.censusFlip, 1);
        cv::flip(buf.censusA, buf.censusB, 1);
        std::swap(buf.censusA, buf.censusFlip);
    }
    else if (!mirrored)
    {
        stages::grayscale(a, buf.grayA);
        stages::grayscale(b, buf.grayB);
        stages::census(buf.grayA, p.censusWindow, buf.censusA);
        stages::census(buf.grayB, p.censusWindow, buf.censusB);
    }
    if (!p.fused)
        stages::costVolume(a, b, buf.censusA, buf.censusB, p.censusWindow, p.range, p.alpha,
                           buf.volume);
    markStage(p, p.fused ? "census" : "census + cost volume");
    if (weights == ViewWeights::PAIR)
    {
        CV_Assert(p.cnn && pairImage);
        p.cnn->edgeWeightsPair(a, *pairImage, buf.wHor, buf.wVert, buf.wHorRight, buf.wVertRight);
        markStage(p, "edge weights (CNN, both views)", false);
    }
    else if (weights == ViewWeights::COMPUTE)
    {
        if (p.cnn)
            p.cnn->edgeWeights(a, buf.wHor, buf.wVert);
        else
            stages::edgeWeights(a, p.sigmaSpatial, p.sigmaColor, buf.wHor, buf.wVert, &buf.scratch);
        markStage(p, p.cnn ? "edge weights (CNN)" : "edge weights (classical)");
    }
    const bool other = weights == ViewWeights::COMPUTED;
    const M& wHor = other ? buf.wHorRight : buf.wHor;
    const M& wVert = other ? buf.wVertRight : buf.wVert;
    if (p.fused)
    {
        if constexpr (std::is_same<M, UMat>::value)
        {
            const stages::FusedPlan plan = stages::fusedPlan(a.size(), p.range);
            if (reusePacked)
                stages::costAggregateWtaMirrored(a.channels(), wHor, wVert, p, plan, buf.fused,
                                                 disp);
            else
                stages::costAggregateWta(a, b, buf.censusA, buf.censusB, wHor, wVert, p, plan,
                                         buf.fused, disp, peakRatio);
        }
        else
            stages::costAggregateWta(a, b, buf.censusA, buf.censusB, wHor, wVert, p, buf.fused,
                                     disp, peakRatio);
        markStage(p, "cost volume + domain transform + winner-takes-all (fused)");
        return;
    }
    stages::domainTransform(buf.volume, wHor, wVert, p.range.numDisparities, p.dtIterations);
    markStage(p, "domain transform");
    stages::wta(buf.volume, a.size(), p.range, p.subpixel, disp, peakRatio);
    markStage(p, "winner-takes-all");
}

/** The whole frame: float disparity of the left view (CV_32F, pixels), after the left-right
check, the fill and the median. Returns a reference to the buffer holding it. The right view's
disparity (with the check) stays in buf.dispRight, the confidence map (p.confidence) in
buf.confidence. */
template <class M>
const M& frameDisparity(const M& left, const M& right, const PipelineParams& p, Buffers<M>& buf)
{
    // The right view is the left-view pipeline on the mirrored pair: flip(R) against flip(L).
    // With the CNN both views' weights are one batch (one launch per layer), computed with the
    // left view's stages, so flip(R) is needed first.
    const bool pair = p.cnn && p.lrCheck;
    if (pair) cv::flip(right, buf.flipA, 1);
    viewDisparity(left, right, p, buf, buf.dispLeft, false,
                  pair ? ViewWeights::PAIR : ViewWeights::COMPUTE, &buf.flipA);
    const M* result = &buf.dispLeft;
    if (p.lrCheck)
    {
        if (!pair) cv::flip(right, buf.flipA, 1);
        if (!reusesPackedViews<M>(p)) cv::flip(left, buf.flipB, 1);
        viewDisparity(buf.flipA, buf.flipB, p, buf, buf.dispView, true,
                      pair ? ViewWeights::COMPUTED : ViewWeights::COMPUTE);
        cv::flip(buf.dispView, buf.dispRight, 1);
        stages::lrCheck(buf.dispLeft, buf.dispRight, p.range, p.maxDiff, buf.labels, &buf.scratch);
        stages::refineOcclusions(buf.dispLeft, left, buf.labels, buf.scratch.occlusionLabels);
        stages::fillInvalid(buf.dispLeft, buf.scratch.occlusionLabels, p.range, buf.filled,
                            &buf.scratch);
        result = &buf.filled;
        markStage(p, "left-right check + fill", false);
        if (p.fillSmoothing)
        {
            const M* smoothLabels = &buf.scratch.occlusionLabels;
            if (smoothsLowConfidence(p))
            {
                stages::lowConfidenceLabels(buf.scratch.occlusionLabels, buf.peakRatio,
                                            p.fillSmoothingConfidence, buf.scratch.smoothLabels);
                smoothLabels = &buf.scratch.smoothLabels;
            }
            stages::weightedMedianFill(buf.filled, *smoothLabels, left, p.range, buf.smoothed,
                                       &buf.scratch);
            result = &buf.smoothed;
            markStage(p, "weighted median of the fill", false);
        }
    }
    if (p.medianSize >= 3)
    {
        stages::medianFilter(*result, p.medianSize, p.range, buf.median);
        result = &buf.median;
        markStage(p, "median", false);
    }
    if (p.confidence)
    {
        stages::confidence(buf.peakRatio, p.lrCheck ? &buf.labels : nullptr, *result, p.range,
                           buf.confidence);
        markStage(p, "confidence", false);
    }
    return *result;
}

}}  // namespace cv::dt

#endif
