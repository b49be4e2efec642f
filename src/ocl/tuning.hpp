// SPDX-License-Identifier: Apache-2.0
// Work-group shapes and vector widths of the kernels that have them (cl/dt_fused.cl, the census
// of cl/cost_volume.cl, the median of cl/lr_check.cl), chosen per device in one place.
#ifndef OPENCV_DT_OCL_TUNING_HPP
#define OPENCV_DT_OCL_TUNING_HPP

#include <opencv2/core/ocl.hpp>
#include <string>

namespace cv { namespace dt { namespace ocl {

struct FusedTuning
{
    int vec = 1;               //!< disparities per work-item vector: 1, 2, 4, 8 or 16
    int lwsK = 64;             //!< work-items per column of dt_vertical_wta (power of two, 1..256)
    bool halfStorage = true;   //!< store the volume as half floats (vload_half / vstore_half)
    int pixelVec = 1;          //!< pixels per work-item of the per-pixel kernels (pixelVec()):
                               //!< 1..16 (16: pack_view writes 16 cells at once too)
    bool columnLocal = false;  //!< dt_vertical_wta keeps its column's top-bottom pass in local
                               //!< memory when it fits, instead of writing it to the volume
    int localWidth = 0;        //!< work-group width of the kernels launched without one
                               //!< (ocl::launch); 0: the driver's choice
    int prefetchRows = 0;      //!< the vertical passes prefetch the row this many rows ahead
                               //!< (0: none)
    bool halfConvert = false;  //!< half storage converts whole vectors with clang's __fp16
                               //!< vectors instead of vload_halfN / vstore_halfN
    bool wideCost = false;     //!< the cost kernel computes two groups of 16 costs at once in
                               //!< 16-bit lanes (vec 16, lwsK 1, clang-based compilers)
    bool vpopcntw = false;     //!< the wide cost counts census bits with x86's vpopcntw: only
                               //!< where the host CPU has AVX512_BITALG (hostHasBitalg)
    int columnsPerItem = 16;   //!< columns per work-item of dt_vertical_wta_pipelined (its first
                               //!< top-bottom pass runs alone, so more columns hide it better)
};

/** Whether the host CPU has AVX512_BITALG (vpopcntw), which the wide cost path of CPU devices
(the host itself) may use. */
bool hostHasBitalg();

/** The tuning for `dev` and `numDisparities`:
- GPUs: one disparity per work-item (vec 1), so consecutive work-items read consecutive floats
  (coalesced), up to 64 work-items per column (the WTA reduces in local memory), one pixel per
  census / median work-item; the column stays in the volume (it is far larger than their local
  memory) and nothing is prefetched (their latency hiding is other work-items).
- CPUs: a whole SIMD register of disparities per work-item (16 floats with AVX-512, else 8) and
  one work-item per column (lwsK 1: the WTA stays in private memory, no barriers), because PoCL
  vectorizes explicit vectors only: as many pixels per grayscale / census / edge-weight /
  median / weighted-median / pack_view work-item; dt_vertical_wta's column in local memory
  (PoCL's is cached host memory, so the top-bottom pass is not written back), as float cells;
  the vertical passes prefetch 16 rows ahead into L2 (a column walk jumps a whole image row per
  step, which the hardware prefetchers do not follow); the cost kernel's 16-bit lanes
  (wideCost), whole-vector half conversions (halfConvert: PoCL splits vstore_half16 in two) and
  vpopcntw where the CPU has it, because the cost kernel is bound by its instruction count;
  LOCAL_WIDTH-wide work-groups for the kernels launched without a size, because PoCL vectorizes
  across a group's work-items and its own choice for odd sizes vectorizes badly.
- Half storage everywhere: it halves the volume traffic that bounds the DT stage, and moves the
  bundled scenes' error rates by far less than their budget (the disparities then differ from
  the reference's by rounding).
The measurements behind each choice are in docs/bandwidth.md ("Why the tuning is what it is").
The environment variable OPENCV_DT_FUSED_TUNING ("vec=8,lwsk=1,half=1,pixvec=4,local=1,lws=16,
prefetch=16,hconv=1,wide=1,vpopcnt=1", any subset) overrides the fields, for measuring
alternatives; a malformed value throws cv::Exception. */
FusedTuning fusedTuning(const cv::ocl::Device& dev, int numDisparities);

/** fusedTuning(dev, any).pixelVec: pixels per work-item of the per-pixel kernels that have a
vector path (grayscale, census, classical edge weights, median, the fill's weighted median,
the CNN's 1x1 convolution, input layer, resize and max-pool). */
int pixelVec(const cv::ocl::Device& dev);

/** Throws cv::Exception with a clear message unless `t` is a valid tuning. */
void checkTuning(const FusedTuning& t);

/** NUM_DISP_PAD of cl/dt_fused.cl: `numDisparities` rounded up to t.vec, the disparities of a
stored cell row and of a local column's row. */
int paddedDisparities(const FusedTuning& t, int numDisparities);

/** Whether dt_vertical_wta keeps a column of `rows` cells of `numDisparities` in local memory
with `t` on `dev`: t.columnLocal and the column (float cells, whatever the volume's) fits in
the device's local memory. */
bool columnInLocal(const FusedTuning& t, const cv::ocl::Device& dev, int rows, int numDisparities);

/** Whether dt_vertical_wta_pipelined serves (lwsK 1, the column in local memory): it keeps two
columns (columnBytes each) in local memory, so they must fit. */
bool pipelinedColumns(const FusedTuning& t, const cv::ocl::Device& dev, int rows,
                      int numDisparities);

/** Bytes of dt_vertical_wta's local column: `rows` rows of the padded disparities, float cells
whatever the volume's. */
size_t columnBytes(const FusedTuning& t, int rows, int numDisparities);

/** Cells per work-item of pack_view (PACK_VEC): 16 with pixelVec 16, else 1. */
int packVec(const FusedTuning& t);

/** The -D options of cl/dt_fused.cl for `t` and `numDisparities`, with COLUMN_LOCAL =
`columnLocal` (columnInLocal). */
std::string tuningOptions(const FusedTuning& t, int numDisparities, bool columnLocal = false);

}}}  // namespace cv::dt::ocl

#endif
