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
    int pixelVec = 1;          //!< pixels per work-item of the census and the median: 1..16
};

/** The tuning for `dev` and `numDisparities`:
- GPUs: one disparity per work-item (vec 1), so consecutive work-items read consecutive floats
  (coalesced), up to 64 work-items per column (the WTA reduces in local memory), one pixel per
  census / median work-item;
- CPUs: a whole SIMD register of disparities per work-item (16 floats with AVX-512, else 8),
  one work-item per column (lwsK 1: the WTA stays in private memory, no barriers), and as many
  pixels per census / median work-item (PoCL vectorizes explicit vectors only).
Half storage is on everywhere: on the CPU device it made the DT stage 17-19 % faster
(interleaved medians, docs/results.md) and changed the bundled scenes' error rates by at most
0.011 points (the budget is 0.1); the disparities then differ from the reference's by rounding
(about 1 % of them, mostly by 1/16 px). On GPUs, bound by the volume traffic it halves, it should
pay more (not measured yet).
The environment variable OPENCV_DT_FUSED_TUNING ("vec=8,lwsk=1,half=1,pixvec=4", any subset) overrides
the fields, for measuring alternatives; a malformed value throws cv::Exception. */
FusedTuning fusedTuning(const cv::ocl::Device& dev, int numDisparities);

/** fusedTuning(dev, any).pixelVec: pixels per work-item of the per-pixel kernels that have a
vector path (census, median). */
int pixelVec(const cv::ocl::Device& dev);

/** Throws cv::Exception with a clear message unless `t` is a valid tuning. */
void checkTuning(const FusedTuning& t);

/** The -D options of cl/dt_fused.cl for `t` and `numDisparities`. */
std::string tuningOptions(const FusedTuning& t, int numDisparities);

}}}  // namespace cv::dt::ocl

#endif
