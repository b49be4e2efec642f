# SPDX-License-Identifier: Apache-2.0
"""stereo_calibration: reads the calibration of a rectified stereo pair, from the files that come
with KITTI, Middlebury 2014 and OpenCV's stereo_calib/stereo_match samples. The Python twin of
samples/stereo_calibration.cpp: the same format detection, checks and messages.

Every error raises SampleError naming the file, the line or key and what is expected.
"""
import math
import os
from dataclasses import dataclass

import cv2
import numpy as np

from sample_error import SampleError

FILE_STORAGE_SUFFIXES = (".yml", ".yaml", ".xml", ".json", ".yml.gz", ".yaml.gz", ".xml.gz")
LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}


@dataclass
class StereoCalibration:
    """What reprojecting a left-view disparity d = x_left - x_right needs: Z = focal * baseline /
    (d + doffs), X = (x - cx) * Z / focal, Y = (y - cy) * Z / focal, in the left rectified
    camera's frame (x right, y down, z forward)."""
    focal: float = 0.0          # focal length of the rectified cameras, pixels
    cx: float = 0.0             # principal point of the left camera, pixels
    cy: float = 0.0
    doffs: float = 0.0          # cx of the right camera minus cx of the left, pixels
    baseline: float = 0.0       # distance between the camera centres, in the file's unit
    metres_per_unit: float = 0.0  # the file's length unit in metres; 0 = unknown (OpenCV files)
    format: str = ""            # "kitti", "kitti-raw", "middlebury2014" or "opencv"


@dataclass
class OpenCVRectification:
    """What rectifying raw images takes, from OpenCV's stereo_calib/stereo_match files (float64)."""
    m1: np.ndarray  # intrinsics.yml: camera matrices and distortion coefficients
    d1: np.ndarray
    m2: np.ndarray
    d2: np.ndarray
    r1: np.ndarray  # extrinsics.yml: rectifying rotations and rectified projections
    r2: np.ndarray
    p1: np.ndarray
    p2: np.ndarray


def fail(path, where, what):
    raise SampleError(f"{path}{', ' + where if where else ''}: {what}")


def read_text_file(path):
    """{key: (line number, value)} of a KITTI ("key: value") or Middlebury ("key=value") file:
    each line is split at its first ':' or '='; other lines are ignored."""
    try:
        with open(path, "rb") as f:
            # Lines end at '\n' only (as std::getline's), not at every break splitlines() knows.
            lines = f.read().decode("utf-8", errors="replace").split("\n")
    except OSError:
        fail(path, "", "cannot open the calibration file")
    entries = {}
    for n, line in enumerate(lines, 1):
        seps = [i for i in (line.find(":"), line.find("=")) if i >= 0]
        if not seps:
            continue
        key, value = line[:min(seps)].strip(" \t\r"), line[min(seps) + 1:].strip(" \t\r")
        if key in entries:
            fail(path, f"line {n}", f"the key {key} is given again (first on line {entries[key][0]}): expected once")
        entries[key] = (n, value)
    return entries


def parse_number(token):
    """A finite float written as C's strtod reads it (no '_' separators, which Python allows)."""
    try:
        v = float(token) if "_" not in token else math.nan
    except ValueError:
        return math.nan
    return v if math.isfinite(v) else math.nan


def numbers(path, entries, key, count, meaning):
    """Exactly `count` finite numbers from an entry; brackets and ';' (Middlebury's matrices)
    count as spaces."""
    if key not in entries:
        fail(path, f"key {key}", f"missing; expected {meaning}")
    line, text = entries[key]
    out = []
    for token in text.translate(str.maketrans("[];", "   ")).split():
        v = parse_number(token)
        if math.isnan(v):
            fail(path, f"line {line} ({key})", f"'{token}' is not a finite number; expected {meaning}")
        out.append(v)
    if len(out) != count:
        fail(path, f"line {line} ({key})", f"has {len(out)} numbers; expected {meaning}")
    return out


def near(a, b):
    return abs(a - b) <= 1e-6 * max(1.0, abs(a))


def from_projections(l, r, path, keys):
    """Rectified horizontal pair from the two 3x4 projections P = K [I | t] (P[0,3] = f * tx):
    same focal length and rows, the right camera on the right (its tx smaller)."""
    where = f"keys {keys}"
    if not l[0, 0] > 0 or not near(l[0, 0], l[1, 1]):
        fail(path, where, "the left projection's focal lengths must be equal and positive (a rectified pair)")
    if not near(l[0, 0], r[0, 0]) or not near(l[1, 1], r[1, 1]) or not near(l[1, 2], r[1, 2]):
        fail(path, where, "the two projections differ in focal length or cy: expected a rectified pair")
    # Not exact: KITTI's P_rect_03 is offset from camera 0 by 2 px vertically (0.5 % of the
    # horizontal offset), from the small residual of its rectification.
    if not near(l[1, 3], r[1, 3]) and abs(l[1, 3] - r[1, 3]) > 1e-2 * abs(l[0, 3] - r[0, 3]):
        fail(path, where, "the cameras are displaced vertically: expected a horizontal (left-right) pair")
    focal = float(l[0, 0])
    c = StereoCalibration(focal=focal, cx=float(l[0, 2]), cy=float(l[1, 2]), doffs=float(r[0, 2] - l[0, 2]),
                          baseline=float(l[0, 3] - r[0, 3]) / focal)
    if not c.baseline > 0:
        fail(path, where, "the right camera is not to the right of the left one (P(0,3) of the right must be "
                          "smaller): expected the left view first")
    return c


def read_kitti(path, entries, left, right, fmt):
    meaning = "12 numbers (a 3x4 projection matrix, row by row)"
    projections = [np.array(numbers(path, entries, key, 12, meaning)).reshape(3, 4) for key in (left, right)]
    c = from_projections(*projections, path, f"{left}/{right}")
    c.metres_per_unit, c.format = 1.0, fmt
    return c


def read_middlebury(path, entries):
    camera = "a 3x3 camera matrix [f 0 cx; 0 f cy; 0 0 1]"
    k0, k1 = numbers(path, entries, "cam0", 9, camera), numbers(path, entries, "cam1", 9, camera)
    c = StereoCalibration(focal=k0[0], cx=k0[2], cy=k0[5], metres_per_unit=1e-3, format="middlebury2014")
    c.doffs = numbers(path, entries, "doffs", 1, "one number (cx of cam1 minus cx of cam0, pixels)")[0]
    c.baseline = numbers(path, entries, "baseline", 1, "one number (the baseline in millimetres)")[0]
    if not c.focal > 0 or not near(k0[0], k1[0]) or not near(k0[5], k1[5]):
        fail(path, "keys cam0/cam1", "expected a rectified pair: equal positive focal lengths and equal cy")
    if not c.baseline > 0:
        fail(path, "key baseline", "expected a positive number of millimetres")
    return c


def is_file_storage(path):
    return any(len(path) > len(s) and path.endswith(s) for s in FILE_STORAGE_SUFFIXES)


def open_file_storage(path):
    # Checked first: FileStorage logs its own error for a missing file.
    if not os.path.isfile(path):
        fail(path, "", "cannot open the OpenCV calibration file")
    fs = cv2.FileStorage()
    try:
        opened = fs.open(path, cv2.FILE_STORAGE_READ)
    except cv2.error as e:
        fail(path, "", f"not a valid OpenCV file: {str(e).strip()}")
    if not opened:
        fail(path, "", "cannot open the OpenCV calibration file")
    return fs


def read_matrix(fs, path, key, rows=None, cols=None):
    """The matrix under key as float64, None if there is none; rows None: any size."""
    try:
        m = fs.getNode(key).mat() if not fs.getNode(key).empty() else None
    except cv2.error:
        m = None
    if m is None or m.size == 0:
        return None
    channels = 1 if m.ndim == 2 else m.shape[2]
    if (rows is not None and m.shape[:2] != (rows, cols)) or channels != 1:
        size = f"{rows}x{cols} " if rows is not None else ""
        fail(path, f"key {key}", f"is {m.shape[0]}x{m.shape[1]}x{channels}; expected a single-channel {size}matrix")
    m = m.astype(np.float64)
    if not np.isfinite(m).all():
        fail(path, f"key {key}", "holds a non-finite value")
    return m


def from_q(q, path):
    """Q of cv::stereoRectify: [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 -1/Tx (cx - cx')/Tx], Tx = -B."""
    if not q[2, 3] > 0 or not q[3, 2] > 0:
        fail(path, "key Q", "expected Q of cv::stereoRectify for a left-right pair (Q(2,3) = f > 0, Q(3,2) = 1/B > 0)")
    baseline = 1.0 / q[3, 2]
    return StereoCalibration(focal=float(q[2, 3]), cx=float(-q[0, 3]), cy=float(-q[1, 3]), baseline=float(baseline),
                             doffs=float(q[3, 3] * baseline))


def read_file_storage(path):
    fs = open_file_storage(path)
    p1, p2 = read_matrix(fs, path, "P1", 3, 4), read_matrix(fs, path, "P2", 3, 4)
    if p1 is not None and p2 is not None:
        c = from_projections(p1, p2, path, "P1/P2")
    else:
        q = read_matrix(fs, path, "Q", 4, 4)
        if q is None:
            fail(path, "", "has neither P1 and P2 nor Q: expected the extrinsics written by cv::stereoRectify "
                           "(OpenCV's stereo_calib sample)")
        c = from_q(q, path)
    c.format = "opencv"
    return c


def read_calibration(path):
    """Reads a calibration file, finding its format from its content: KITTI raw
    calib_cam_to_cam.txt (P_rect_02:, P_rect_03:, metres), KITTI odometry/object/stereo calib.txt
    (P2:, P3:, metres), Middlebury 2014 calib.txt (cam0=, cam1=, doffs=, baseline=, millimetres),
    or an OpenCV FileStorage file (.yml, .yaml, .xml, .json) with P1 and P2 or Q as written by
    cv::stereoRectify (the unit of T, unknown). KITTI's are colour cameras 2 (left) and 3 (right)."""
    if is_file_storage(path):
        return read_file_storage(path)
    entries = read_text_file(path)
    if "P_rect_02" in entries:
        return read_kitti(path, entries, "P_rect_02", "P_rect_03", "kitti-raw")
    if "P2" in entries:
        return read_kitti(path, entries, "P2", "P3", "kitti")
    if "cam0" in entries:
        return read_middlebury(path, entries)
    fail(path, "", "unknown calibration format: expected KITTI (P_rect_02:/P_rect_03: or P2:/P3: lines), "
                   "Middlebury 2014 (cam0=, cam1=, doffs=, baseline=) or an OpenCV .yml/.xml with P1, P2 or Q")


def read_opencv_rectification(intrinsics_path, extrinsics_path):
    """M1, D1, M2, D2 from the intrinsics and R1, R2, P1, P2 from the extrinsics (as
    cv::stereoRectify writes them in OpenCV's stereo_calib sample)."""
    files = {intrinsics_path: (open_file_storage(intrinsics_path), "intrinsics file (M1, D1, M2, D2)"),
             extrinsics_path: (open_file_storage(extrinsics_path), "extrinsics file (R, T, R1, R2, P1, P2, Q)")}

    def need(path, key, rows=None, cols=None):
        fs, what = files[path]
        m = read_matrix(fs, path, key, rows, cols)
        if m is None:
            fail(path, f"key {key}", f"missing; expected OpenCV's {what}")
        return m
    i, e = intrinsics_path, extrinsics_path
    r = OpenCVRectification(m1=need(i, "M1", 3, 3), d1=need(i, "D1"), m2=need(i, "M2", 3, 3), d2=need(i, "D2"),
                            r1=need(e, "R1", 3, 3), r2=need(e, "R2", 3, 3), p1=need(e, "P1", 3, 4),
                            p2=need(e, "P2", 3, 4))
    for key, d in (("D1", r.d1), ("D2", r.d2)):
        if min(d.shape) != 1 or d.size not in (4, 5, 8, 12, 14):
            fail(i, f"key {key}", "expected a row or column of 4, 5, 8, 12 or 14 distortion coefficients")
    return r


def parse_length_unit(unit):
    """A length unit ("m", "cm", "mm") in metres."""
    if unit not in LENGTH_UNITS:
        raise SampleError(f"unknown length unit '{unit}': expected m, cm or mm")
    return LENGTH_UNITS[unit]


def load_calibration(calib_path, intrinsics_path, extrinsics_path, unit):
    """The calibration the sample's flags name: either calib_path or extrinsics_path (an OpenCV
    file), read by read_calibration; intrinsics_path is only checked to come with extrinsics_path;
    unit ("m", "cm", "mm"), when not empty, sets the baseline's unit (overriding the format's)."""
    if calib_path and (intrinsics_path or extrinsics_path):
        raise SampleError("give the calibration either as --calib=FILE or as -i=intrinsics.yml "
                          "-e=extrinsics.yml, not both")
    if intrinsics_path and not extrinsics_path:
        raise SampleError("-i=intrinsics.yml needs -e=extrinsics.yml (its P1, P2 or Q give the rectified geometry)")
    if extrinsics_path and not is_file_storage(extrinsics_path):
        fail(extrinsics_path, "", "expected an OpenCV extrinsics file (.yml, .yaml, .xml or .json)")
    c = read_calibration(calib_path or extrinsics_path)
    if unit:
        c.metres_per_unit = parse_length_unit(unit)
    return c


def reprojection_matrix(c):
    """The 4x4 matrix of cv2.reprojectImageTo3D for this calibration (that of cv2.stereoRectify:
    [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 1/B doffs/B])."""
    return np.array([[1, 0, 0, -c.cx],
                     [0, 1, 0, -c.cy],
                     [0, 0, 0, c.focal],
                     [0, 0, 1.0 / c.baseline, c.doffs / c.baseline]], dtype=np.float64)
