// SPDX-License-Identifier: Apache-2.0
// opencv_dt.StereoDTMatcher and opencv_dt.StereoDTMatcher_create.
#pragma once

#include <pybind11/pybind11.h>

namespace opencv_dt_python {

/** Adds the StereoDTMatcher class, its factory and its constants to `m`. */
void bindStereoDTMatcher(pybind11::module_& m);

}  // namespace opencv_dt_python
