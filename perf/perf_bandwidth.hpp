// SPDX-License-Identifier: Apache-2.0
// The bandwidth rows of opencv_dt_perf (perf_bandwidth.cpp): device copy bandwidth and the
// DT stage's bytes moved per frame with the achieved bytes/s.
#ifndef OPENCV_DT_PERF_BANDWIDTH_HPP
#define OPENCV_DT_PERF_BANDWIDTH_HPP

#include <opencv2/core.hpp>

#include <vector>

/** Registers DeviceCopy, and DTStage_FusedFloat / _FusedHalf / _Simple for each of `sizes` (width,
height, numDisparities). `tiny`: one iteration each and a small copy (smoke run). */
void registerBandwidthBenchmarks(const std::vector<cv::Vec3i>& sizes, bool tiny);

#endif
