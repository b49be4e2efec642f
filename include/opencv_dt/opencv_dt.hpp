// SPDX-License-Identifier: Apache-2.0
// Umbrella header of opencv_dt.
#ifndef OPENCV_DT_HPP
#define OPENCV_DT_HPP

#include "opencv_dt/stereo_dt_matcher.hpp"

#endif
