// SPDX-License-Identifier: Apache-2.0
#ifndef OPENCV_DT_EXPORT_HPP
#define OPENCV_DT_EXPORT_HPP

/** Marks what libopencv_dt exports: the library is built with hidden visibility, so only the
declarations carrying this macro are part of its ABI. OpenCV's CV_EXPORTS cannot serve: on Linux
it is empty unless CVAPI_EXPORTS is defined, which would also export OpenCV's own inline code. */
#if defined(__GNUC__) && __GNUC__ >= 4
#define OPENCV_DT_EXPORTS __attribute__((visibility("default")))
#else
#define OPENCV_DT_EXPORTS
#endif

#endif
