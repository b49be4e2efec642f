// SPDX-License-Identifier: Apache-2.0
// The cost volume's size limits, counted in 64 bits: the checks compute() makes before it
// allocates the volume, on the C++ reference path and on OpenCL.
#ifndef OPENCV_DT_VOLUME_LIMITS_HPP
#define OPENCV_DT_VOLUME_LIMITS_HPP

#include <opencv2/core.hpp>

#include <cstdint>

namespace cv { namespace dt {

/** Bytes of a float volume of size.area() x numDisparities cells. */
int64_t volumeBytes(Size size, int numDisparities);

/** The reference path's volume in host memory: throws when the volume is larger than
`memoryBytes` (0: unknown, no check). */
void checkHostVolume(Size size, int numDisparities, int64_t memoryBytes);

/** The machine's physical memory in bytes, or 0 where the system does not say. */
int64_t hostMemoryBytes();

}}  // namespace cv::dt

#endif
