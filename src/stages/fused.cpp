// SPDX-License-Identifier: Apache-2.0
// Launchers of cl/dt_fused.cl, the Mat overload (the reference stages in sequence) and the
// bytes the kernels move.
#include "stages/fused.hpp"

#include "ocl/program.hpp"
#include "pipeline.hpp"

#include <algorithm>

namespace cv { namespace dt { namespace stages {

namespace {

void checkInputs(Size size, int type, Size rs, int rtype, Size cl, Size cr, Size wh, Size wv,
                 int iterations)
{
    CV_Assert(type == rtype && size == rs && cl == size && cr == size && wh == size && wv == size);
    if (iterations < 1)
        CV_Error(Error::StsOutOfRange,
                 cv::format("costAggregateWta: iterations = %d; expected >= 1", iterations));
}

// The -D options of every dt_fused.cl kernel of a view: the plan's, the images' and p's.
std::string fusedOptions(const FusedPlan& plan, int channels, const PipelineParams& p,
                         bool confidence)
{
    return plan.options + ocl::define("CN", channels) +
           ocl::define("CENSUS_R", p.censusWindow / 2) +
           ocl::define("SUBPIXEL", p.subpixel ? 1 : 0) +
           ocl::define("CONFIDENCE", confidence ? 1 : 0);
}

// One work-group per row (horizontal kernels) or column (vertical ones).
struct Groups
{
    size_t perRow[2], perCol[2], local[2];
    explicit Groups(const FusedPlan& plan)
        : perRow{ size_t(plan.tuning.lwsK), size_t(plan.size.height) },
          perCol{ size_t(plan.tuning.lwsK), size_t(plan.size.width) }, local{
              size_t(plan.tuning.lwsK), 1
          }
    {}
};

// The costs with the horizontal passes of the first iteration. The volume is write-only for
// the host's bookkeeping: the kernel reads back only cells it has written itself.
void costHorizontal(const FusedPlan& plan, const std::string& opts, const UMat& reference,
                    const UMat& match, const UMat& wHor, float alpha, UMat& volume)
{
    using cv::ocl::KernelArg;
    const Groups groups(plan);
    cv::ocl::Kernel k = ocl::getKernel("dt_fused", "cost_dt_horizontal", opts);
    k.args(KernelArg::PtrReadOnly(reference), KernelArg::PtrReadOnly(match), plan.packPad,
           plan.packStride, KernelArg::PtrReadOnly(wHor), KernelArg::PtrWriteOnly(volume),
           plan.size.height, plan.size.width, plan.range.minDisparity, alpha);
    ocl::launch(k, "cost_dt_horizontal", 2, groups.perRow, groups.local);
}

// dtIterations > 1: the first iteration's vertical passes and the middle ones' both passes on
// the stored volume; only the last iteration's vertical passes are fused with the WTA.
void storedIterations(const FusedPlan& plan, const std::string& opts, const UMat& wHor,
                      const UMat& wVert, int iterations, UMat& volume)
{
    using cv::ocl::KernelArg;
    const Groups groups(plan);
    const int rows = plan.size.height, cols = plan.size.width;
    for (int it = 1; it < iterations; ++it)
    {
        cv::ocl::Kernel kv = ocl::getKernel("dt_fused", "dt_vertical_stored", opts);
        kv.args(KernelArg::PtrReadWrite(volume), KernelArg::PtrReadOnly(wVert), rows, cols);
        ocl::launch(kv, "dt_vertical_stored", 2, groups.perCol, groups.local);
        cv::ocl::Kernel kh = ocl::getKernel("dt_fused", "dt_horizontal_stored", opts);
        kh.args(KernelArg::PtrReadWrite(volume), KernelArg::PtrReadOnly(wHor), rows, cols);
        ocl::launch(kh, "dt_horizontal_stored", 2, groups.perRow, groups.local);
    }
}

// The last vertical passes fused with the WTA: on CPUs (lwsK 1, the column in local memory)
// the pipelined kernel when two columns fit.
void verticalWta(const FusedPlan& plan, const std::string& opts, const UMat& wVert, UMat& volume,
                 UMat& disp, UMat* peakRatio)
{
    using cv::ocl::KernelArg;
    const int rows = plan.size.height, cols = plan.size.width, minD = plan.range.minDisparity;
    if (plan.pipelined)
    {
        const int perItem = plan.tuning.columnsPerItem;
        cv::ocl::Kernel k = ocl::getKernel("dt_fused", "dt_vertical_wta_pipelined", opts);
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadOnly(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, minD, perItem,
                                    KernelArg::Local(2 * plan.columnBytes));
        const size_t items[2] = { 1, size_t((cols + perItem - 1) / perItem) };
        const size_t one[2] = { 1, 1 };
        ocl::launch(k, "dt_vertical_wta_pipelined", 2, items, one);
        return;
    }
    const Groups groups(plan);
    cv::ocl::Kernel k = ocl::getKernel("dt_fused", "dt_vertical_wta", opts);
    if (plan.columnLocal)  // the top-bottom pass stays in local memory: the volume is only read
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadOnly(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, minD, KernelArg::Local(plan.columnBytes));
    else
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadWrite(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, minD);
    ocl::launch(k, "dt_vertical_wta", 2, groups.perCol, groups.local);
}

// Stages 1 + 3 + 4 of the view whose packed rows are `reference` against `match`, with the
// view's fusedOptions (CONFIDENCE iff `peakRatio`).
void aggregate(const UMat& reference, const UMat& match, const UMat& wHor, const UMat& wVert,
               const PipelineParams& p, const FusedPlan& plan, const std::string& opts,
               UMat& volume, UMat& disp, UMat* peakRatio)
{
    const Size size = plan.size;
    CV_Assert(wHor.type() == CV_32F && wVert.type() == CV_32F && wHor.isContinuous() &&
              wVert.isContinuous() && wHor.size() == size && wVert.size() == size);
    if (p.dtIterations < 1)
        CV_Error(Error::StsOutOfRange,
                 cv::format("costAggregateWta: iterations = %d; expected >= 1", p.dtIterations));
    CV_Assert(reference.cols == plan.packStride && match.cols == plan.packStride);
    // The stored volume: float, or half floats in a CV_16S buffer of the same cell count.
    volume.create(size.height, size.width * plan.paddedDisparities,
                  plan.tuning.halfStorage ? CV_16S : CV_32F);
    disp.create(size, CV_32F);
    if (peakRatio) peakRatio->create(size, CV_32F);
    costHorizontal(plan, opts, reference, match, wHor, p.alpha, volume);
    storedIterations(plan, opts, wHor, wVert, p.dtIterations, volume);
    verticalWta(plan, opts, wVert, volume, disp, peakRatio);
}

// One view into its packed rows (pack_view): the channels, then the census in three 16-bit
// words; `mirror`: the right view, mirrored.
void packView(const UMat& src, const UMat& census, const FusedPlan& plan, const std::string& opts,
              bool mirror, UMat& packed)
{
    const int rows = plan.size.height;
    packed.create((src.channels() + 3) * rows, plan.packStride, CV_16U);
    cv::ocl::Kernel k = ocl::getKernel("dt_fused", "pack_view", opts);
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(src), cv::ocl::KernelArg::PtrReadOnly(census),
           cv::ocl::KernelArg::PtrWriteOnly(packed), rows, plan.size.width, mirror ? 1 : 0,
           plan.packPad, plan.packStride);
    const size_t cells[2] = { size_t((plan.packStride + plan.packVec - 1) / plan.packVec),
                              size_t(rows) };
    ocl::launch(k, "pack_view", 2, cells);
}

void checkPlan(const FusedPlan& plan, Size size, const DisparityRange& range)
{
    if (plan.size != size || plan.range.minDisparity != range.minDisparity ||
        plan.range.numDisparities != range.numDisparities)
        CV_Error(Error::StsBadArg,
                 cv::format("costAggregateWta: the plan is for %dx%d, disparities %d..%d; the "
                            "view is %dx%d, disparities %d..%d; expected a plan of its size and "
                            "range (fusedPlan)",
                            plan.size.width, plan.size.height, plan.range.minDisparity,
                            plan.range.last(), size.width, size.height, range.minDisparity,
                            range.last()));
}

}  // namespace

FusedPlan fusedPlan(const ocl::FusedTuning& tuning, Size size, const DisparityRange& range)
{
    ocl::checkTuning(tuning);
    const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
    const int D = range.numDisparities;
    FusedPlan plan;
    plan.tuning = tuning;
    plan.size = size;
    plan.range = range;
    plan.paddedDisparities = ocl::paddedDisparities(tuning, D);
    plan.columnLocal = ocl::columnInLocal(tuning, dev, size.height, D);
    plan.pipelined = plan.columnLocal && ocl::pipelinedColumns(tuning, dev, size.height, D);
    plan.columnBytes = ocl::columnBytes(tuning, size.height, D);
    plan.packVec = ocl::packVec(tuning);
    // Both views' packed rows have the same shape: padded on the left and the right for the
    // matches x - d, min_disp <= d < min_disp + DP, of every column x (+ tuning.vec: the cost
    // kernel's wide path reads a second group past an odd last one).
    plan.packPad = std::max(0, -range.minDisparity);
    plan.packStride = plan.packPad + size.width +
                      std::max(0, range.minDisparity + plan.paddedDisparities - 1) + tuning.vec;
    plan.options = ocl::tuningOptions(tuning, D, plan.columnLocal);
    return plan;
}

FusedPlan fusedPlan(Size size, const DisparityRange& range)
{
    return fusedPlan(ocl::fusedTuning(cv::ocl::Device::getDefault(), range.numDisparities), size,
                     range);
}

void costAggregateWta(const Mat& left, const Mat& right, const Mat& censusLeft,
                      const Mat& censusRight, const Mat& wHor, const Mat& wVert,
                      const PipelineParams& p, FusedScratch<Mat>& scratch, Mat& disp,
                      Mat* peakRatio)
{
    checkInputs(left.size(), left.type(), right.size(), right.type(), censusLeft.size(),
                censusRight.size(), wHor.size(), wVert.size(), p.dtIterations);
    costVolume(left, right, censusLeft, censusRight, p.censusWindow, p.range, p.alpha,
               scratch.volume);
    domainTransform(scratch.volume, wHor, wVert, p.range.numDisparities, p.dtIterations);
    wta(scratch.volume, left.size(), p.range, p.subpixel, disp, peakRatio);
}

void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, const UMat& wHor, const UMat& wVert,
                      const PipelineParams& p, const FusedPlan& plan, FusedScratch<UMat>& scratch,
                      UMat& disp, UMat* peakRatio)
{
    checkInputs(left.size(), left.type(), right.size(), right.type(), censusLeft.size(),
                censusRight.size(), wHor.size(), wVert.size(), p.dtIterations);
    CV_Assert(left.depth() == CV_8U && (left.channels() == 1 || left.channels() == 3));
    CV_Assert(censusLeft.type() == CV_32SC2 && censusRight.type() == CV_32SC2 &&
              censusLeft.isContinuous() && censusRight.isContinuous());
    checkPlan(plan, left.size(), p.range);
    const std::string opts = fusedOptions(plan, left.channels(), p, peakRatio != nullptr);
    // Each view packed once: the left one as it is, the right one mirrored. The mirrored pair
    // (flip(right), flip(left)) is then the same two buffers with their roles swapped
    // (costAggregateWtaMirrored).
    packView(left, censusLeft, plan, opts, false, scratch.packedLeft);
    packView(right, censusRight, plan, opts, true, scratch.packedRight);
    aggregate(scratch.packedLeft, scratch.packedRight, wHor, wVert, p, plan, opts, scratch.volume,
              disp, peakRatio);
}

void costAggregateWtaMirrored(int channels, const UMat& wHor, const UMat& wVert,
                              const PipelineParams& p, const FusedPlan& plan,
                              FusedScratch<UMat>& scratch, UMat& disp)
{
    checkPlan(plan, plan.size, p.range);
    const int planes = (channels + 3) * plan.size.height, pstride = plan.packStride;
    if (scratch.packedLeft.rows != planes || scratch.packedRight.rows != planes ||
        scratch.packedLeft.cols != pstride || scratch.packedRight.cols != pstride)
        CV_Error(Error::StsBadArg,
                 cv::format("costAggregateWtaMirrored: the packed views are %dx%d and %dx%d; "
                            "expected %dx%d from a costAggregateWta call on the same size, "
                            "channels, range and tuning",
                            scratch.packedLeft.cols, scratch.packedLeft.rows,
                            scratch.packedRight.cols, scratch.packedRight.rows, pstride, planes));
    const std::string opts = fusedOptions(plan, channels, p, false);
    aggregate(scratch.packedRight, scratch.packedLeft, wHor, wVert, p, plan, opts, scratch.volume,
              disp, nullptr);
}

}}}  // namespace cv::dt::stages
