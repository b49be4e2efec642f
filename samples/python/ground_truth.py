# SPDX-License-Identifier: Apache-2.0
"""ground_truth: the ground-truth reader and error metrics of samples/python/stereo_dt_match.py,
the Python twins of tools/common/disparity_io.cpp (readPFM, readDisparityGT) and
tools/common/metrics.hpp (toFloatDisparity, computeErrorStats with INVALID_AS_ERROR)."""
import re

import cv2
import numpy as np

from sample_error import SampleError

# Pf|PF, width, height, scale, then exactly one whitespace byte before the floats.
PFM_HEADER = re.compile(rb"\s*(P[fF])\s+(\d+)\s+(\d+)\s+(\S+)\s")


def read_pfm(path):
    """Channel 0 of a PFM as float32, rows top-down. Only the scale's sign counts (byte order:
    > 0 big-endian), as in every stereo tool; cv2.imread would divide by its magnitude."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise SampleError(f"cannot open {path}: {e.strerror}") from None
    m = PFM_HEADER.match(data)
    w, h = (int(m.group(2)), int(m.group(3))) if m else (0, 0)
    try:
        scale = float(m.group(4)) if m else 0.0
    except ValueError:
        scale = 0.0
    if not 0 < w <= 1 << 20 or not 0 < h <= 1 << 20 or scale == 0:
        raise SampleError(f"not a PFM file (expected Pf/PF, width, height, a non-zero scale): {path}")
    cn = 3 if m.group(1) == b"PF" else 1
    if len(data) - m.end() < w * h * cn * 4:
        raise SampleError(f"truncated PFM file: {path}")
    values = np.frombuffer(data, ">f4" if scale > 0 else "<f4", w * h * cn, m.end())
    return values.reshape(h, w, cn)[::-1, :, 0].astype(np.float32)


def read_disparity_gt(path, scale):
    """The ground truth in pixels (stored values / scale, PFM included); a SampleError when it
    has no pixel with a disparity (finite and > 0)."""
    if path.endswith(".pfm"):
        gt = read_pfm(path)
    else:
        raw = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if raw is None:
            raise SampleError(f"cannot read {path}")
        gt = (raw[:, :, 0] if raw.ndim == 3 else raw).astype(np.float32)
    if scale != 1.0:
        gt = gt * np.float32(1.0 / scale)  # float arithmetic, as cv::Mat::convertTo
    if not has_gt(gt).any():
        raise SampleError(f"the ground truth {path} has no pixel with a disparity (finite and > 0): "
                          "nothing to evaluate")
    return gt


def has_gt(gt):
    with np.errstate(invalid="ignore"):
        return np.isfinite(gt) & (gt > 0)


def error_stats(disp, gt, min_disparity):
    """(count, bad-1, bad-2, bad-3, D1, EPE) over the pixels with GT. A pixel without a
    disparity (< min_disparity) is bad for every threshold and D1 and left out of EPE."""
    known = has_gt(gt)
    d, g = disp[known].astype(np.float32), gt[known]
    valid = d >= np.float32(min_disparity)
    e = np.abs(d[valid] - g[valid])  # float32, as the C++ metrics
    n, invalid = int(known.sum()), int((~valid).sum())
    bad = [100.0 * (np.count_nonzero(e > t) + invalid) / n for t in (1, 2, 3)]
    d1 = 100.0 * (np.count_nonzero((e > 3) & (e > np.float32(0.05) * np.abs(g[valid]))) + invalid) / n
    epe = float(e.astype(np.float64).sum() / e.size) if e.size else 0.0
    return (n, *bad, d1, epe)
