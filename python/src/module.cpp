// SPDX-License-Identifier: Apache-2.0
// The compiled part of the opencv_dt package (opencv_dt/_opencv_dt*.so); opencv_dt/__init__.py
// re-exports it.
#include "error.hpp"
#include "matcher_binding.hpp"

PYBIND11_MODULE(_opencv_dt, m)
{
    m.doc() = "opencv_dt: dense stereo matching by domain-transform cost aggregation on OpenCL, "
              "a drop-in for cv2.StereoSGBM (see help(opencv_dt.StereoDTMatcher)).";
    m.attr("__version__") = OPENCV_DT_VERSION;
    opencv_dt_python::registerErrorType(m);
    opencv_dt_python::bindStereoDTMatcher(m);
}
