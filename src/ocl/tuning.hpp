// Work-group shapes and vector widths of the fused kernels (cl/dt_fused.cl), chosen per device
// in one place: tuning.cpp.
#ifndef OPENCV_DT_OCL_TUNING_HPP
#define OPENCV_DT_OCL_TUNING_HPP

#include <opencv2/core/ocl.hpp>
#include <string>

namespace cv { namespace dt { namespace ocl {

struct FusedTuning
{
    int vec = 1;               //!< disparities per work-item vector: 1, 2, 4, 8 or 16
    int lwsK = 64;             //!< work-items per column of dt_vertical_wta (power of two, 1..256)
    bool halfStorage = false;  //!< store the volume as half floats (vload_half / vstore_half)
};

/** The tuning for `dev` and `numDisparities`:
- GPUs: one disparity per work-item (vec 1), so consecutive work-items read consecutive floats
  (coalesced), and up to 64 work-items per column (the WTA reduces in local memory);
- CPUs: a whole SIMD register of disparities per work-item (16 floats with AVX-512, else 8) and
  one work-item per column (lwsK 1: the WTA stays in private memory, no barriers).
The environment variable OPENCV_DT_FUSED_TUNING ("vec=8,lwsk=1,half=1", any subset) overrides
the fields, for measuring alternatives; a malformed value throws cv::Exception. */
FusedTuning fusedTuning(const cv::ocl::Device& dev, int numDisparities);

/** Throws cv::Exception with a clear message unless `t` is a valid tuning. */
void checkTuning(const FusedTuning& t);

/** The -D options of cl/dt_fused.cl for `t` and `numDisparities`. */
std::string tuningOptions(const FusedTuning& t, int numDisparities);

}}}  // namespace cv::dt::ocl

#endif
