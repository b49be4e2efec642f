# SPDX-License-Identifier: Apache-2.0
"""stereo_geometry: a left-view disparity map to 3D points, depth in millimetres and a coloured
PLY point cloud through a StereoCalibration, and the rectification of raw views with OpenCV's
files. The Python twin of samples/stereo_geometry.cpp and samples/stereo_rectifier.cpp.
"""
import cv2
import numpy as np

from sample_error import SampleError
from stereo_calibration import reprojection_matrix

PLY_VERTEX = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1")])


def reproject_disparity(disparity, calib, min_disparity):
    """3D points (HxWx3 float32 X, Y, Z in metres, left rectified camera's frame) of a float32
    disparity in pixels; NaN where there is no point: no disparity (below min_disparity - 0.5,
    the matcher writes min_disparity - 1), a non-finite one, or d + doffs <= 0 (at or beyond
    infinity)."""
    if disparity.dtype != np.float32 or disparity.ndim != 2:
        raise SampleError("the disparity must be a float32 HxW map in pixels")
    if not calib.metres_per_unit > 0:
        raise SampleError("the calibration's length unit is unknown (OpenCV files store T in the units of the "
                          "calibration pattern): give it with --calib-unit=m|cm|mm")
    if not calib.focal > 0 or not calib.baseline > 0:
        raise SampleError("the calibration needs a positive focal length and baseline")
    points = cv2.reprojectImageTo3D(disparity, reprojection_matrix(calib), handleMissingValues=False,
                                    ddepth=cv2.CV_32F)
    # In float32 like the C++ sample's Mat *= double, so that both write the same numbers.
    points *= np.float32(calib.metres_per_unit)
    with np.errstate(invalid="ignore"):
        # d + doffs > 0 is the same as W > 0, which also keeps Z finite and positive.
        valid = (np.isfinite(disparity) & (disparity >= np.float32(min_disparity - 0.5))
                 & (disparity.astype(np.float64) + calib.doffs > 0) & np.isfinite(points[:, :, 2]))
    points[~valid] = np.nan
    return points


def depth_millimetres(points):
    """uint16 round(Z * 1000) (half to even, like OpenCV's saturate_cast), 0 where there is no
    point, 65535 for depths beyond 65.535 m."""
    z = points[:, :, 2].astype(np.float64)
    with np.errstate(invalid="ignore"):
        known = np.isfinite(z) & (z > 0)
    return np.where(known, np.clip(np.rint(np.nan_to_num(z) * 1000.0), 0, 65535), 0).astype(np.uint16)


def count_points(points):
    """The points that are not NaN (the vertices write_point_cloud writes)."""
    return int(np.count_nonzero(np.isfinite(points[:, :, 2])))


def write_point_cloud(path, points, image):
    """Writes the points that are not NaN, in row order, coloured by the image (uint8 BGR or
    grey of the points' size), as a binary little-endian PLY: x, y, z float in metres; red,
    green, blue uchar."""
    if image.shape[:2] != points.shape[:2] or image.dtype != np.uint8 or image.ndim not in (2, 3) or \
            (image.ndim == 3 and image.shape[2] not in (1, 3)):
        raise SampleError("the point cloud's colours must be an 8-bit image of the disparity's size")
    if len(path) < 5 or not path.endswith(".ply"):
        raise SampleError(f"the point cloud file must end in .ply: {path}")
    rgb = cv2.cvtColor(image, cv2.COLOR_GRAY2RGB) if image.ndim == 2 or image.shape[2] == 1 else \
        cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    keep = np.isfinite(points[:, :, 2])
    vertices = np.empty(int(keep.sum()), PLY_VERTEX)
    for i, axis in enumerate("xyz"):
        vertices[axis] = points[:, :, i][keep]
    for i, channel in enumerate(("red", "green", "blue")):
        vertices[channel] = rgb[:, :, i][keep]
    header = ("ply\nformat binary_little_endian 1.0\ncomment written by opencv_dt's stereo_dt_match.py\n"
              f"element vertex {len(vertices)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
    try:
        with open(path, "wb") as f:
            f.write(header.encode("ascii"))
            f.write(vertices.tobytes())
    except OSError as e:
        raise SampleError(f"cannot write {path}: {e.strerror}") from None


class StereoRectifier:
    """Remaps each view through cv2.initUndistortRectifyMap(M, D, R, P) of an
    OpenCVRectification, as OpenCV's stereo_match sample does with -i and -e; the maps are built
    for the first frame's size and rebuilt when it changes."""

    def __init__(self, rectification):
        self.calib = rectification
        self.size = None
        self.maps = None

    def rectify(self, left, right):
        """Rectified, undistorted views (bilinear), in the frame of P1 and P2."""
        if left.shape[:2] != right.shape[:2]:
            raise SampleError("the left and right views differ in size")
        size = (left.shape[1], left.shape[0])
        if size != self.size:
            c = self.calib
            self.maps = [cv2.initUndistortRectifyMap(m, d, r, p, size, cv2.CV_16SC2)
                         for m, d, r, p in ((c.m1, c.d1, c.r1, c.p1), (c.m2, c.d2, c.r2, c.p2))]
            self.size = size
        return tuple(cv2.remap(view, x, y, cv2.INTER_LINEAR) for view, (x, y) in zip((left, right), self.maps))
