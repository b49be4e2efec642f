// SPDX-License-Identifier: Apache-2.0
// opencv_dt.error: the Python face of cv::Exception, like cv2.error.
#pragma once

#include <pybind11/pybind11.h>

namespace opencv_dt_python {

/** Adds `error` (a RuntimeError subclass) to `m` and translates every cv::Exception that
leaves a bound function into it: str() is OpenCV's full message, and the attributes code, err
(the library's message alone), func, file and line are those of cv2.error. */
void registerErrorType(pybind11::module_& m);

}  // namespace opencv_dt_python
