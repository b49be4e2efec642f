// SPDX-License-Identifier: Apache-2.0
// Stages 1 + 3 + 4 fused (cl/dt_fused.cl): from the census to the disparity of one view, with
// the cost volume stored once. The simple stages (stages.hpp) stay the reference.
#ifndef OPENCV_DT_STAGES_FUSED_HPP
#define OPENCV_DT_STAGES_FUSED_HPP

#include "ocl/tuning.hpp"
#include "stages/stages.hpp"

#include <string>

namespace cv { namespace dt {

struct PipelineParams;  // pipeline.hpp

namespace stages {

/** What costAggregateWta keeps across frames: the stored volume (the Mat path: the reference
volume) and, on the device, both views packed for the cost kernel: the channels and the census
code in 16-bit planes, the right view mirrored, both in padded rows (pack_view in
dt_fused.cl). */
template <class M> struct FusedScratch
{
    M volume, packedLeft, packedRight;
};

/** How the fused kernels run one view of a given size and range on the current device: the
tuning and everything derived from it, resolved once (fusedPlan) and passed to every launch. */
struct FusedPlan
{
    ocl::FusedTuning tuning;
    Size size;
    DisparityRange range;
    int paddedDisparities = 0;  //!< NUM_DISP_PAD: numDisparities rounded up to tuning.vec
    bool columnLocal = false;   //!< dt_vertical_wta keeps its column in local memory
                                //!< (ocl::columnInLocal)
    bool pipelined = false;     //!< dt_vertical_wta_pipelined serves (ocl::pipelinedColumns)
    size_t columnBytes = 0;     //!< bytes of one such column (ocl::columnBytes)
    int packVec = 1;            //!< cells per work-item of pack_view (ocl::packVec)
    int packPad = 0;            //!< zero cells left of column 0 in the packed rows
    int packStride = 0;         //!< cells per packed row
    std::string options;        //!< the tuning's -D options (ocl::tuningOptions)
};

/** The plan of `tuning` (checked: cv::Exception if invalid) for `size` and `range` on the
current device; without `tuning`, the device's own (ocl::fusedTuning). */
FusedPlan fusedPlan(const ocl::FusedTuning& tuning, Size size, const DisparityRange& range);
FusedPlan fusedPlan(Size size, const DisparityRange& range);

/** The disparity of `left` against `right`: costVolume, then domainTransform with
p.dtIterations, then wta, in one call, with p's censusWindow, range, alpha and subpixel.
`scratch` is kept by the caller so that it is reused across frames. On Mats it runs those three
reference stages; on UMats the fused kernels as `plan` says (of left's size and p.range, else
cv::Exception). With float storage the result is identical to the simple stages; with half
storage the stored volume is rounded to half precision. `peakRatio`: also the WTA's
confidence, as wta() gives it (CONFIDENCE of cl/dt_fused.cl; identical with float storage). */
void costAggregateWta(const Mat& left, const Mat& right, const Mat& censusLeft,
                      const Mat& censusRight, const Mat& wHor, const Mat& wVert,
                      const PipelineParams& p, FusedScratch<Mat>& scratch, Mat& disp,
                      Mat* peakRatio = nullptr);
void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, const UMat& wHor, const UMat& wVert,
                      const PipelineParams& p, const FusedPlan& plan, FusedScratch<UMat>& scratch,
                      UMat& disp, UMat* peakRatio = nullptr);

/** The right view's disparity after a costAggregateWta call on UMats (left, right): the same
as costAggregateWta(flip(right), flip(left), their census, ...) (frameDisparity's mirrored pair)
with the right view's weights `wHor`, `wVert` (of flip(right)), from the views that call packed:
the mirrored right view is the reference and the left view the match, so nothing is flipped or
packed again. `channels`, p and `plan` must be that call's; cv::Exception otherwise. */
void costAggregateWtaMirrored(int channels, const UMat& wHor, const UMat& wVert,
                              const PipelineParams& p, const FusedPlan& plan,
                              FusedScratch<UMat>& scratch, UMat& disp);

}  // namespace stages
}}  // namespace cv::dt

#endif
