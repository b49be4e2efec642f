# SPDX-License-Identifier: Apache-2.0
"""opencv_dt: dense stereo matching by domain-transform cost aggregation on OpenCL, a drop-in
for cv2.StereoSGBM on numpy arrays.

    import cv2, numpy, opencv_dt
    matcher = opencv_dt.StereoDTMatcher_create(numDisparities=128)
    disparity = matcher.compute(cv2.imread("left.png"), cv2.imread("right.png"))  # int16, x16

help(opencv_dt.StereoDTMatcher) has the whole API.
"""
from ._opencv_dt import (
    StereoDTMatcher,
    StereoDTMatcher_create,
    StereoDTMatcher_EXEC_AUTO,
    StereoDTMatcher_EXEC_OPENCL,
    StereoDTMatcher_EXEC_REFERENCE,
    __version__,
    error,
)

__all__ = [
    "StereoDTMatcher",
    "StereoDTMatcher_create",
    "StereoDTMatcher_EXEC_AUTO",
    "StereoDTMatcher_EXEC_OPENCL",
    "StereoDTMatcher_EXEC_REFERENCE",
    "error",
]
