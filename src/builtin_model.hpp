// SPDX-License-Identifier: Apache-2.0
// The default edge-CNN model, embedded at build time (cmake/EmbedModel.cmake, models/README.md).
#ifndef OPENCV_DT_BUILTIN_MODEL_HPP
#define OPENCV_DT_BUILTIN_MODEL_HPP

#include <cstddef>

namespace cv { namespace dt {

struct BuiltinModel
{
    const unsigned char* data;
    size_t size;
    const char* name;  //!< file name in models/, reported as the weights' source "builtin:<name>"
};

BuiltinModel builtinModel();

}}  // namespace cv::dt

#endif
