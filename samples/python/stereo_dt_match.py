#!/usr/bin/env python3
"""stereo_dt_match.py: disparity of a rectified pair with opencv_dt.StereoDTMatcher, the Python
twin of samples/stereo_dt_match.cpp (the same flags, the same output files and lines).

    stereo_dt_match.py LEFT RIGHT [--max-disparity=N] [--min-disparity=N]
                       [--disparity=OUT.pfm|OUT.png] [--color=OUT.png] [--gt=GT --gt-scale=S]
                       [--no-lr] [--cpu] [--weights=MODEL.safetensors]
"""
import argparse
import sys
import time

import cv2
import numpy as np

import opencv_dt


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Dense stereo with opencv_dt.StereoDTMatcher (domain-transform cost aggregation)")
    p.add_argument("left", help="left image (reference)")
    p.add_argument("right", help="right image")
    p.add_argument("--max-disparity", type=int, default=128,
                   help="number of disparities searched (numDisparities, as in OpenCV's stereo_match)")
    p.add_argument("--min-disparity", type=int, default=0, help="smallest disparity searched")
    p.add_argument("--disparity", default="",
                   help="write the disparity: .pfm (float pixels) or .png (16-bit, disparity*256, 0 = invalid)")
    p.add_argument("--color", default="", help="write a colourized disparity map (.png)")
    p.add_argument("--gt", default="", help="ground-truth disparity (PNG/PGM/PFM) to evaluate against")
    p.add_argument("--gt-scale", type=float, default=1.0,
                   help="divide the ground truth's stored values by this (e.g. 256 for KITTI, 4 for teddy)")
    p.add_argument("--no-lr", action="store_true", help="no left-right check and fill")
    p.add_argument("--cpu", action="store_true", help="run the C++ reference path instead of OpenCL")
    p.add_argument("--weights", default="",
                   help="learned edge weights: a safetensors file (docs/weights-format.md) or "
                        "builtin:<name> (the embedded model, see models/README.md); prints the model "
                        "and the time per stage")
    return p.parse_args(argv)


def write_disparity(path, disp, min_disparity):
    valid = disp > min_disparity - 0.5
    if path.endswith(".pfm"):
        out = disp.copy()
        out[~valid] = np.inf  # PFM: inf = invalid
    else:
        # KITTI convention: uint16 = disparity * 256, 0 = invalid (negative disparities clipped),
        # rounded half to even like OpenCV's convertTo.
        out = np.clip(np.rint(disp * 256.0), 0, 65535).astype(np.uint16)
        out[~valid] = 0
    if not cv2.imwrite(path, out):
        raise SystemExit(f"cannot write {path}")


def write_color(path, disp, min_disparity, num_disparities):
    # Valid disparities map to [0, 255] (non-negative, so the absolute value changes nothing).
    n = cv2.convertScaleAbs(disp, alpha=255.0 / num_disparities,
                            beta=-255.0 * min_disparity / num_disparities)
    color = cv2.applyColorMap(n, cv2.COLORMAP_JET)
    color[disp < min_disparity - 0.5] = 0
    if not cv2.imwrite(path, color):
        raise SystemExit(f"cannot write {path}")


def evaluate(disp, gt_path, gt_scale):
    stored = cv2.imread(gt_path, cv2.IMREAD_UNCHANGED)
    if stored is None:
        raise SystemExit(f"error: cannot read the ground truth {gt_path}")
    if stored.ndim == 3:
        stored = stored[:, :, 0]
    gt = stored if stored.dtype == np.float32 else stored.astype(np.float32) * np.float32(1.0 / gt_scale)
    if gt.shape != disp.shape:
        raise SystemExit("error: the ground truth and the images differ in size")
    known = (gt > 0) & np.isfinite(gt)  # 0 / inf = no ground truth
    g = gt[known].astype(np.float64)
    e = np.abs(disp[known].astype(np.float64) - g)
    n = float(known.sum())
    if n == 0:
        print("ground truth: no pixel has a ground-truth disparity")
        return
    bad = [100 * np.count_nonzero(e > t) / n for t in (1, 2, 3)]
    d1 = 100 * np.count_nonzero((e > 3) & (e > 0.05 * g)) / n
    print("ground truth: %.0f pixels  bad-1 %.2f%%  bad-2 %.2f%%  bad-3 %.2f%%  D1 %.2f%%  EPE %.3f px"
          % (n, bad[0], bad[1], bad[2], d1, e.sum() / n))


def print_stage_times(matcher):
    """Host time per stage, and on OpenCL the device time from profiling events."""
    host, device = matcher.getStageTimes(), matcher.getStageDeviceTimes()
    for i, (name, ms) in enumerate(host):
        if i < len(device):
            print("  %-40s %8.1f ms (device %8.1f ms)" % (name, ms, device[i][1]))
        else:
            print("  %-40s %8.1f ms" % (name, ms))
    if matcher.getDeviceMemoryUsage() > 0:
        print("  device memory held: %.1f MiB" % (matcher.getDeviceMemoryUsage() / 1048576.0))


def main(argv):
    args = parse_args(argv)
    left, right = cv2.imread(args.left, cv2.IMREAD_COLOR), cv2.imread(args.right, cv2.IMREAD_COLOR)
    if left is None or right is None:
        print(f"cannot read {args.left if left is None else args.right}", file=sys.stderr)
        return 1
    try:
        matcher = opencv_dt.StereoDTMatcher_create(args.max_disparity, args.min_disparity)
        if args.no_lr:
            matcher.setDisp12MaxDiff(-1)
        if args.cpu:
            matcher.setExecutionMode(opencv_dt.StereoDTMatcher.EXEC_REFERENCE)
        if args.weights:
            matcher.setWeights(args.weights)
            print(f"model: {matcher.getWeightsInfo()}")

        matcher.compute(left, right, dtype=np.float32)  # warm-up: builds the OpenCL programs
        start = time.perf_counter()
        disp = matcher.compute(left, right, dtype=np.float32)
        ms = (time.perf_counter() - start) * 1000
        print(f"device: {matcher.getDeviceInfo()}")
        print("compute(): %.1f ms for %dx%d, %d disparities from %d"
              % (ms, left.shape[1], left.shape[0], args.max_disparity, args.min_disparity))
        if args.weights:
            # One more run that waits after every stage, to report where the time goes.
            matcher.setProfiling(True)
            disp = matcher.compute(left, right, dtype=np.float32)
            print_stage_times(matcher)

        if args.disparity:
            write_disparity(args.disparity, disp, args.min_disparity)
        if args.color:
            write_color(args.color, disp, args.min_disparity, args.max_disparity)
        if args.gt:
            evaluate(disp, args.gt, args.gt_scale)
    except opencv_dt.error as e:
        print(f"error: {e.err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
