// SPDX-License-Identifier: Apache-2.0
// The OpenCL sources of cl/*.cl, embedded at build time (see cmake/EmbedKernels.cmake).
#ifndef OPENCV_DT_OCL_EMBEDDED_KERNELS_HPP
#define OPENCV_DT_OCL_EMBEDDED_KERNELS_HPP

#include <vector>

namespace cv { namespace dt { namespace ocl {

struct EmbeddedKernel
{
    const char* file;    //!< base name of the .cl file, e.g. "cost_volume"
    const char* source;  //!< its whole text
};

const std::vector<EmbeddedKernel>& embeddedKernels();

}}}  // namespace cv::dt::ocl

#endif
