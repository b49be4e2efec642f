// SPDX-License-Identifier: Apache-2.0
// numpy <-> cv::Mat for the module, written once: the images compute() accepts (what cv2.imread
// returns), the dtype of its result, and the result handed to numpy without a copy.
#pragma once

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace opencv_dt_python {

namespace py = pybind11;

/** A uint8 HxW or HxWx3 (BGR) array viewed as a CV_8UC1 / CV_8UC3 Mat. `owner` keeps the memory
alive: the caller's array when its rows are contiguous pixels (a slice is a Mat ROI with the
slice's row step), else a C-contiguous copy (flipped, strided, planar or Fortran-ordered arrays). */
struct InputImage
{
    py::array owner;
    cv::Mat mat;
};

/** Checks `image` and views it as a Mat; `what` names it in messages ("left", "right").
Raises TypeError (not an ndarray, not uint8) or ValueError (shape, empty). Needs the GIL. */
InputImage toInputImage(const py::handle& image, const char* what);

/** CV_16S for numpy.int16 (disparity * 16, like cv2), CV_32F for numpy.float32 (pixels).
Raises TypeError when `dtype` is not a dtype, ValueError for any other dtype. */
int outputDepth(const py::handle& dtype);

/** A numpy array over `mat`'s pixels (CV_16SC1 or CV_32FC1), owning the Mat. */
py::array toArray(const cv::Mat& mat);

}  // namespace opencv_dt_python
