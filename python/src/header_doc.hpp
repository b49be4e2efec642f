// SPDX-License-Identifier: Apache-2.0
// The docstrings of the bound methods: the doxygen comments of stereo_dt_matcher.hpp, extracted
// at build time by python/tools/header_docs.py into header_docs.hpp.
#pragma once

#include "header_docs.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace opencv_dt_python {

/** The comment of the `overload`-th declaration of `name` in the header. Throws (and the module
fails to import) when the header has none, so a method cannot lose its documentation silently. */
inline const char* headerDoc(const char* name, int overload = 0)
{
    for (const HeaderDoc& d : kHeaderDocs)
        if (std::strcmp(d.name, name) == 0 && overload-- == 0) return d.text;
    throw std::logic_error(std::string("opencv_dt: stereo_dt_matcher.hpp has no doxygen comment "
                                       "for ") +
                           name);
}

}  // namespace opencv_dt_python
