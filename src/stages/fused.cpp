// Launchers of cl/dt_fused.cl, the Mat overload (the reference stages in sequence) and the
// bytes the kernels move.
#include "stages/fused.hpp"

#include "ocl/program.hpp"

#include <algorithm>

namespace cv { namespace dt { namespace stages {

namespace {

int paddedDisparities(int D, int vec) { return (D + vec - 1) / vec * vec; }

void checkInputs(Size size, int type, Size rs, int rtype, Size cl, Size cr, Size wh, Size wv,
                 int iterations)
{
    CV_Assert(type == rtype && size == rs && cl == size && cr == size && wh == size && wv == size);
    if (iterations < 1)
        CV_Error(Error::StsOutOfRange,
                 cv::format("costAggregateWta: iterations = %d; expected >= 1", iterations));
}

}  // namespace

void costAggregateWta(const Mat& left, const Mat& right, const Mat& censusLeft,
                      const Mat& censusRight, int window, const DisparityRange& range,
                      float alpha, const Mat& wHor, const Mat& wVert, int iterations,
                      bool subpixel, FusedScratch<Mat>& scratch, Mat& disp, Mat* peakRatio)
{
    checkInputs(left.size(), left.type(), right.size(), right.type(), censusLeft.size(),
                censusRight.size(), wHor.size(), wVert.size(), iterations);
    costVolume(left, right, censusLeft, censusRight, window, range, alpha, scratch.volume);
    domainTransform(scratch.volume, wHor, wVert, range.numDisparities, iterations);
    wta(scratch.volume, left.size(), range, subpixel, disp, peakRatio);
}

void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, int window, const DisparityRange& range,
                      float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                      bool subpixel, FusedScratch<UMat>& scratch, UMat& disp, UMat* peakRatio)
{
    costAggregateWta(left, right, censusLeft, censusRight, window, range, alpha, wHor, wVert,
                     iterations, subpixel,
                     ocl::fusedTuning(cv::ocl::Device::getDefault(), range.numDisparities),
                     scratch, disp, peakRatio);
}

namespace {

// Both views' packed rows (pack_view) have the same shape: padded on the left and the right for
// the matches x - d, min_disp <= d < min_disp + DP, of every column x (+ tuning.vec: the cost
// kernel's wide path reads a second group past an odd last one).
int packPad(const DisparityRange& range) { return std::max(0, -range.minDisparity); }
int packStride(int cols, const DisparityRange& range, const ocl::FusedTuning& tuning)
{
    const int DP = paddedDisparities(range.numDisparities, tuning.vec);
    return packPad(range) + cols + std::max(0, range.minDisparity + DP - 1) + tuning.vec;
}

std::string fusedOptions(const ocl::FusedTuning& tuning, const DisparityRange& range, int rows,
                         int channels, int window, bool subpixel, bool confidence,
                         bool* columnLocal)
{
    *columnLocal = ocl::columnInLocal(tuning, cv::ocl::Device::getDefault(), rows,
                                      range.numDisparities);
    return ocl::tuningOptions(tuning, range.numDisparities, *columnLocal) +
           ocl::define("CN", channels) + ocl::define("CENSUS_R", window / 2) +
           ocl::define("SUBPIXEL", subpixel ? 1 : 0) + ocl::define("CONFIDENCE", confidence ? 1 : 0);
}

// Stages 1 + 3 + 4 of the view whose packed rows are `reference` against `match`, with the
// caller's fusedOptions (CONFIDENCE iff `peakRatio`).
void aggregate(const UMat& reference, const UMat& match, Size size, const DisparityRange& range,
               float alpha, const UMat& wHor, const UMat& wVert, int iterations,
               const ocl::FusedTuning& tuning, const std::string& opts, bool columnLocal,
               UMat& volume, UMat& disp, UMat* peakRatio)
{
    CV_Assert(wHor.type() == CV_32F && wVert.type() == CV_32F && wHor.isContinuous() &&
              wVert.isContinuous() && wHor.size() == size && wVert.size() == size);
    if (iterations < 1)
        CV_Error(Error::StsOutOfRange,
                 cv::format("costAggregateWta: iterations = %d; expected >= 1", iterations));
    const int rows = size.height, cols = size.width, D = range.numDisparities;
    const int DP = paddedDisparities(D, tuning.vec);
    // The stored volume: float, or half floats in a CV_16S buffer of the same cell count.
    volume.create(rows, cols * DP, tuning.halfStorage ? CV_16S : CV_32F);
    disp.create(size, CV_32F);
    if (peakRatio) peakRatio->create(size, CV_32F);
    using cv::ocl::KernelArg;
    const int pad = packPad(range), pstride = packStride(cols, range, tuning);
    CV_Assert(reference.cols == pstride && match.cols == pstride);
    // One work-group per row (horizontal kernels) or column (vertical ones).
    const size_t perRow[2] = { size_t(tuning.lwsK), size_t(rows) };
    const size_t perCol[2] = { size_t(tuning.lwsK), size_t(cols) };
    const size_t local[2] = { size_t(tuning.lwsK), 1 };
    {
        // The volume is write-only for the host's bookkeeping: the kernel reads back only
        // cells it has written itself.
        cv::ocl::Kernel k = ocl::getKernel("dt_fused", "cost_dt_horizontal", opts);
        k.args(KernelArg::PtrReadOnly(reference), KernelArg::PtrReadOnly(match), pad, pstride,
               KernelArg::PtrReadOnly(wHor), KernelArg::PtrWriteOnly(volume), rows, cols,
               range.minDisparity, alpha);
        ocl::launch(k, "cost_dt_horizontal", 2, perRow, local);
    }
    // dtIterations > 1: finish the first iteration's vertical passes and run the middle ones on
    // the stored volume; only the last iteration's vertical passes are fused with the WTA.
    for (int it = 1; it < iterations; ++it)
    {
        cv::ocl::Kernel kv = ocl::getKernel("dt_fused", "dt_vertical_stored", opts);
        kv.args(KernelArg::PtrReadWrite(volume), KernelArg::PtrReadOnly(wVert), rows, cols);
        ocl::launch(kv, "dt_vertical_stored", 2, perCol, local);
        cv::ocl::Kernel kh = ocl::getKernel("dt_fused", "dt_horizontal_stored", opts);
        kh.args(KernelArg::PtrReadWrite(volume), KernelArg::PtrReadOnly(wHor), rows, cols);
        ocl::launch(kh, "dt_horizontal_stored", 2, perRow, local);
    }
    // CPUs (lwsK 1, the column in local memory): the pipelined kernel when two columns fit
    const size_t column = ocl::columnBytes(tuning, rows, D);
    if (columnLocal && ocl::pipelinedColumns(tuning, cv::ocl::Device::getDefault(), rows, D))
    {
        const int perItem = tuning.columnsPerItem;
        cv::ocl::Kernel k = ocl::getKernel("dt_fused", "dt_vertical_wta_pipelined", opts);
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadOnly(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, range.minDisparity, perItem,
                                    KernelArg::Local(2 * column));
        const size_t items[2] = { 1, size_t((cols + perItem - 1) / perItem) };
        const size_t one[2] = { 1, 1 };
        ocl::launch(k, "dt_vertical_wta_pipelined", 2, items, one);
        return;
    }
    cv::ocl::Kernel k = ocl::getKernel("dt_fused", "dt_vertical_wta", opts);
    if (columnLocal)  // the top-bottom pass stays in local memory: the volume is only read
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadOnly(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, range.minDisparity, KernelArg::Local(column));
    else
        ocl::argsWithOptionalOutput(k, peakRatio, KernelArg::PtrReadWrite(volume),
                                    KernelArg::PtrReadOnly(wVert), KernelArg::PtrWriteOnly(disp),
                                    rows, cols, range.minDisparity);
    ocl::launch(k, "dt_vertical_wta", 2, perCol, local);
}

}  // namespace

void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, int window, const DisparityRange& range,
                      float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                      bool subpixel, const ocl::FusedTuning& tuning, FusedScratch<UMat>& scratch,
                      UMat& disp, UMat* peakRatio)
{
    checkInputs(left.size(), left.type(), right.size(), right.type(), censusLeft.size(),
                censusRight.size(), wHor.size(), wVert.size(), iterations);
    CV_Assert(left.depth() == CV_8U && (left.channels() == 1 || left.channels() == 3));
    CV_Assert(censusLeft.type() == CV_32SC2 && censusRight.type() == CV_32SC2 &&
              censusLeft.isContinuous() && censusRight.isContinuous());
    ocl::checkTuning(tuning);
    const int rows = left.rows, cols = left.cols;
    bool columnLocal = false;
    const std::string opts = fusedOptions(tuning, range, rows, left.channels(), window, subpixel,
                                          peakRatio != nullptr, &columnLocal);
    // Each view packed once (pack_view): the left one as it is, the right one mirrored. The
    // mirrored pair (flip(right), flip(left)) is then the same two buffers with their roles
    // swapped (costAggregateWtaMirrored).
    const int pad = packPad(range), pstride = packStride(cols, range, tuning);
    for (int i = 0; i < 2; ++i)
    {
        const UMat& src = i == 0 ? left : right;
        const UMat& census = i == 0 ? censusLeft : censusRight;
        UMat& packed = i == 0 ? scratch.packedLeft : scratch.packedRight;
        // the channels, then the census in three 16-bit words
        packed.create((left.channels() + 3) * rows, pstride, CV_16U);
        cv::ocl::Kernel k = ocl::getKernel("dt_fused", "pack_view", opts);
        k.args(cv::ocl::KernelArg::ReadOnlyNoSize(src), cv::ocl::KernelArg::PtrReadOnly(census),
               cv::ocl::KernelArg::PtrWriteOnly(packed), rows, cols, i, pad, pstride);
        const int packVec = ocl::packVec(tuning);  // PACK_VEC cells per work-item
        const size_t cells[2] = { size_t((pstride + packVec - 1) / packVec), size_t(rows) };
        ocl::launch(k, "pack_view", 2, cells);
    }
    aggregate(scratch.packedLeft, scratch.packedRight, left.size(), range, alpha, wHor, wVert,
              iterations, tuning, opts, columnLocal, scratch.volume, disp, peakRatio);
}

void costAggregateWtaMirrored(Size size, int channels, int window, const DisparityRange& range,
                              float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                              bool subpixel, FusedScratch<UMat>& scratch, UMat& disp)
{
    costAggregateWtaMirrored(size, channels, window, range, alpha, wHor, wVert, iterations,
                             subpixel,
                             ocl::fusedTuning(cv::ocl::Device::getDefault(), range.numDisparities),
                             scratch, disp);
}

void costAggregateWtaMirrored(Size size, int channels, int window, const DisparityRange& range,
                              float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                              bool subpixel, const ocl::FusedTuning& tuning,
                              FusedScratch<UMat>& scratch, UMat& disp)
{
    ocl::checkTuning(tuning);
    const int planes = (channels + 3) * size.height, pstride = packStride(size.width, range, tuning);
    if (scratch.packedLeft.rows != planes || scratch.packedRight.rows != planes ||
        scratch.packedLeft.cols != pstride || scratch.packedRight.cols != pstride)
        CV_Error(Error::StsBadArg,
                 cv::format("costAggregateWtaMirrored: the packed views are %dx%d and %dx%d; "
                            "expected %dx%d from a costAggregateWta call on the same size, "
                            "channels, range and tuning",
                            scratch.packedLeft.cols, scratch.packedLeft.rows,
                            scratch.packedRight.cols, scratch.packedRight.rows, pstride, planes));
    bool columnLocal = false;
    const std::string opts =
        fusedOptions(tuning, range, size.height, channels, window, subpixel, false, &columnLocal);
    aggregate(scratch.packedRight, scratch.packedLeft, size, range, alpha, wHor, wVert,
              iterations, tuning, opts, columnLocal, scratch.volume, disp, nullptr);
}

Traffic fusedTraffic(Size size, int channels, int numDisparities, int iterations,
                     const ocl::FusedTuning& tuning, bool columnLocal)
{
    const double px = double(size.area());
    const double V = px * paddedDisparities(numDisparities, tuning.vec) *
                     (tuning.halfStorage ? 2.0 : 4.0);
    const double img = 2.0 * px * channels, census = 2.0 * px * 8, w = px * 4, disp = px * 4;
    const double packed = 2.0 * px * 2 * (channels + 3);
    Traffic t;
    // pack_view reads the images and the census and writes both packed, 2 (channels + 3) bytes
    // a pixel (the padding not counted). cost_dt_horizontal: LR writes, RL reads and writes.
    // dt_vertical_wta: TB reads and writes, BT reads (with the columns in local memory: TB
    // reads). Each extra iteration: dt_vertical_stored + dt_horizontal_stored, two passes of
    // reads and writes each.
    t.volumeBytes = 3 * V + (columnLocal ? 1 : 3) * V + (iterations - 1) * 8 * V;
    t.otherBytes = (img + census + packed) + (packed + w) + (w + disp) + (iterations - 1) * 2 * w;
    return t;
}

Traffic simpleTraffic(Size size, int channels, int numDisparities, int iterations)
{
    const double px = double(size.area());
    const double V = px * numDisparities * 4.0;
    const double img = 2.0 * px * channels, census = 2.0 * px * 8, w = px * 4, disp = px * 4;
    Traffic t;
    // cost_volume writes; dt_horizontal and dt_vertical read and write in each of their two
    // passes; wta reads.
    t.volumeBytes = V + iterations * 8 * V + V;
    t.otherBytes = img + census + iterations * 2 * w + disp;
    return t;
}

}}}  // namespace cv::dt::stages
