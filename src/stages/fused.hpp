// Stages 1 + 3 + 4 fused (cl/dt_fused.cl): from the census to the disparity of one view, with
// the cost volume stored once. The simple stages (stages.hpp) stay the reference.
#ifndef OPENCV_DT_STAGES_FUSED_HPP
#define OPENCV_DT_STAGES_FUSED_HPP

#include "ocl/tuning.hpp"
#include "stages/stages.hpp"

namespace cv { namespace dt { namespace stages {

/** What costAggregateWta keeps across frames: the stored volume (the Mat path: the reference
volume) and, on the device, both views packed for the cost kernel: the channels and the census
code in 16-bit planes, the right view mirrored, both in padded rows (pack_view in
dt_fused.cl). */
template <class M>
struct FusedScratch
{
    M volume, packedLeft, packedRight;
};

/** The disparity of `left` against `right`: costVolume, then domainTransform with `iterations`,
then wta, in one call. `scratch` is kept by the caller so that it is reused across frames.
On Mats it runs those three reference stages; on UMats the fused kernels with the tuning of the
current device (ocl::fusedTuning). With float storage the result is identical to the simple
stages; with half storage the stored volume is rounded to half precision. `peakRatio`: also the
WTA's confidence, as wta() gives it (CONFIDENCE of cl/dt_fused.cl; identical with float storage).
*/
void costAggregateWta(const Mat& left, const Mat& right, const Mat& censusLeft,
                      const Mat& censusRight, int window, const DisparityRange& range,
                      float alpha, const Mat& wHor, const Mat& wVert, int iterations,
                      bool subpixel, FusedScratch<Mat>& scratch, Mat& disp,
                      Mat* peakRatio = nullptr);
void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, int window, const DisparityRange& range,
                      float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                      bool subpixel, FusedScratch<UMat>& scratch, UMat& disp,
                      UMat* peakRatio = nullptr);
/** The same with an explicit tuning (tests run the GPU shapes on a CPU device and back). */
void costAggregateWta(const UMat& left, const UMat& right, const UMat& censusLeft,
                      const UMat& censusRight, int window, const DisparityRange& range,
                      float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                      bool subpixel, const ocl::FusedTuning& tuning, FusedScratch<UMat>& scratch,
                      UMat& disp, UMat* peakRatio = nullptr);

/** The right view's disparity after a costAggregateWta call on UMats (left, right): the same
as costAggregateWta(flip(right), flip(left), their census, ...) (frameDisparity's mirrored pair)
with the right view's weights `wHor`, `wVert` (of flip(right)), from the views that call packed:
the mirrored right view is the reference and the left view the match, so nothing is flipped or
packed again. `size`, `channels`, `window`, `range`, and the tuning must be that call's;
cv::Exception otherwise. */
void costAggregateWtaMirrored(Size size, int channels, int window, const DisparityRange& range,
                              float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                              bool subpixel, FusedScratch<UMat>& scratch, UMat& disp);
void costAggregateWtaMirrored(Size size, int channels, int window, const DisparityRange& range,
                              float alpha, const UMat& wHor, const UMat& wVert, int iterations,
                              bool subpixel, const ocl::FusedTuning& tuning,
                              FusedScratch<UMat>& scratch, UMat& disp);

/** Bytes the kernels of one view read and write, for the benchmarks' bytes/s. Every read and
write of a volume cell is counted; the images, census, weights and disparities once per kernel
that touches them (their re-reads by neighbouring work-items hit the cache). */
struct Traffic
{
    double volumeBytes = 0, otherBytes = 0;
    double total() const { return volumeBytes + otherBytes; }
};
/** The fused kernels (costAggregateWta on UMats with `tuning`); `columnLocal`: whether
dt_vertical_wta kept its columns in local memory (ocl::columnInLocal), reading the volume once. */
Traffic fusedTraffic(Size size, int channels, int numDisparities, int iterations,
                     const ocl::FusedTuning& tuning, bool columnLocal = false);
/** The simple kernels: costVolume + domainTransform + wta. */
Traffic simpleTraffic(Size size, int channels, int numDisparities, int iterations);

}}}  // namespace cv::dt::stages

#endif
