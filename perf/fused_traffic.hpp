// SPDX-License-Identifier: Apache-2.0
// The benchmarks' model of the bytes the DT kernels move, for their bytes/s (perf_bandwidth.cpp);
// tests/test_fused.cpp checks its counts, so the test binary compiles fused_traffic.cpp too.
#ifndef OPENCV_DT_PERF_FUSED_TRAFFIC_HPP
#define OPENCV_DT_PERF_FUSED_TRAFFIC_HPP

#include "ocl/tuning.hpp"

#include <opencv2/core.hpp>

namespace cv { namespace dt { namespace stages {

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
