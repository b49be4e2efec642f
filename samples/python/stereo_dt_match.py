#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""stereo_dt_match.py: disparity of a rectified pair with opencv_dt.StereoDTMatcher, the Python
twin of samples/stereo_dt_match.cpp (the same flags, the same output files and lines).

    stereo_dt_match.py LEFT RIGHT [--max-disparity=N] [--min-disparity=N]
                       [--disparity=OUT.pfm|OUT.png] [--color=OUT.png] [--gt=GT --gt-scale=S]
                       [--no-lr] [--cpu] [--weights=MODEL.safetensors]
                       [--calib=FILE | -i=intrinsics.yml -e=extrinsics.yml] [--calib-unit=m|cm|mm]
                       [--pointcloud=OUT.ply] [--depth=OUT.png]
    stereo_dt_match.py --video=SIDE_BY_SIDE.avi | LEFT_%06d.png RIGHT_%06d.png  [--max-frames=N]
                       [outputs as above, each a pattern with one %d: --disparity=disp_%06d.png ...]

The calibration readers and the 3D writers are in stereo_calibration.py and stereo_geometry.py,
the video input in frame_source.py, the --gt evaluation in ground_truth.py, beside this file. A
user error (a bad flag, file or frame) prints "error: ..." and exits with 1.
"""
import argparse
import sys
import time
from dataclasses import dataclass

import cv2
import numpy as np

import opencv_dt
from frame_source import format_frame_path, is_frame_pattern, print_frame_times, run_frames, sequences, side_by_side
from ground_truth import error_stats, read_disparity_gt
from sample_error import SampleError
from stereo_calibration import StereoCalibration, load_calibration, read_opencv_rectification
from stereo_geometry import StereoRectifier, count_points, depth_millimetres, reproject_disparity, write_point_cloud


EXAMPLES = """examples:
  stereo_dt_match.py im0.png im1.png --max-disparity=256 --calib=calib.txt --pointcloud=cloud.ply --depth=depth.png
  stereo_dt_match.py raw_l.png raw_r.png -i=intrinsics.yml -e=extrinsics.yml --calib-unit=mm --depth=depth.png
  stereo_dt_match.py --video=side_by_side.avi --calib=calib.txt --depth=out/depth_%06d.png
  stereo_dt_match.py left/%06d.png right/%06d.png --max-frames=100

A bad flag, file or frame prints "error: ..." and exits with 1."""


class ArgumentParser(argparse.ArgumentParser):
    """Exits with 1 on a bad command line, as every other user error (argparse's default is 2)."""

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(1, f"error: {message}\n")


def gt_scale(text):
    """--gt-scale: a finite number in [1e-9, 1e9], as the C++ sample's realFlag."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 1e-9 <= value <= 1e9:  # also rejects nan
        raise argparse.ArgumentTypeError(f"--gt-scale={text}: expected a number in [1e-09, 1e+09]")
    return value


def parse_args(argv):
    p = ArgumentParser(
        description="Dense stereo with opencv_dt.StereoDTMatcher (domain-transform cost aggregation)",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("left", nargs="?", help="left image (reference), or a sequence of them: a printf pattern such "
                                           "as left_%%06d.png")
    p.add_argument("right", nargs="?", help="right image, or a sequence of them (right_%%06d.png)")
    p.add_argument("--max-disparity", type=int, default=128,
                   help="number of disparities searched (numDisparities, as in OpenCV's stereo_match)")
    p.add_argument("--min-disparity", type=int, default=0, help="smallest disparity searched")
    p.add_argument("--disparity", default="",
                   help="write the disparity: .pfm (float pixels) or .png (16-bit, disparity*256, 0 = invalid)")
    p.add_argument("--color", default="", help="write a colourized disparity map (.png)")
    p.add_argument("--gt", default="", help="ground-truth disparity (PNG/PGM/PFM) to evaluate against")
    p.add_argument("--gt-scale", type=gt_scale, default=1.0,
                   help="divide the ground truth's stored values by this (e.g. 256 for KITTI, 4 for teddy)")
    p.add_argument("--no-lr", action="store_true", help="no left-right check and fill")
    p.add_argument("--cpu", action="store_true", help="run the C++ reference path instead of OpenCL")
    p.add_argument("--weights", default="",
                   help="learned edge weights: a safetensors file (docs/weights-format.md) or "
                        "builtin:<name> (the embedded model, see models/README.md); prints the model "
                        "and the time per stage")
    add_three_d_video_args(p)
    return p, p.parse_args(argv)


def add_three_d_video_args(p):
    p.add_argument("--calib", default="",
                   help="calibration of the rectified pair: KITTI calib_cam_to_cam.txt (P_rect_02/03) or calib.txt "
                        "(P2/P3), Middlebury 2014 calib.txt (cam0, cam1, doffs, baseline), or an OpenCV .yml/.xml "
                        "with P1, P2 or Q (cv2.stereoRectify)")
    p.add_argument("-i", default="", metavar="INTRINSICS",
                   help="OpenCV stereo_match's intrinsics.yml (M1, D1, M2, D2), with -e: the raw views are then "
                        "undistorted and rectified (R1, P1 / R2, P2) before matching, as in OpenCV's sample")
    p.add_argument("-e", default="", metavar="EXTRINSICS",
                   help="OpenCV stereo_match's extrinsics.yml (R, T, R1, R2, P1, P2, Q): the rectified geometry; "
                        "alone, the views must already be rectified")
    p.add_argument("--calib-unit", default="",
                   help="length unit of the calibration's baseline: m, cm or mm (KITTI: m, Middlebury: mm; needed "
                        "for OpenCV files)")
    p.add_argument("--pointcloud", default="",
                   help="write the 3D points as a binary PLY (x, y, z float in metres, left camera frame; red, "
                        "green, blue uchar), pixels without a disparity left out; needs --calib or -e")
    p.add_argument("--depth", default="",
                   help="write the depth as a 16-bit PNG in millimetres (0 = no depth, clipped at 65535); needs "
                        "--calib or -e")
    p.add_argument("--video", default="",
                   help="side-by-side stereo video (left half = left view), read with cv2.VideoCapture, instead of "
                        "LEFT RIGHT; LEFT and RIGHT may also be two image sequences, printf patterns numbered from 0 "
                        "or 1 (left_%%06d.png). Outputs are then one file per frame: patterns with one %%d, "
                        "numbered from 0")
    p.add_argument("--max-frames", type=int, default=0,
                   help="video or sequences: stop after this many frames (0 = all)")


def write_image(path, image):
    try:
        written = cv2.imwrite(path, image)
    except cv2.error:  # e.g. no writer for the extension
        written = False
    if not written:
        raise SampleError(f"cannot write {path}")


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
    write_image(path, out)


def write_color(path, disp, min_disparity, num_disparities):
    # Valid disparities map to [0, 255] (non-negative, so the absolute value changes nothing).
    n = cv2.convertScaleAbs(disp, alpha=255.0 / num_disparities,
                            beta=-255.0 * min_disparity / num_disparities)
    color = cv2.applyColorMap(n, cv2.COLORMAP_JET)
    color[disp < min_disparity - 0.5] = 0
    write_image(path, color)


def evaluate(disp, gt_path, gt_scale, min_disparity):
    gt = read_disparity_gt(gt_path, gt_scale)
    if gt.shape != disp.shape:
        raise SampleError("the ground truth and the images differ in size")
    print("ground truth: %d pixels  bad-1 %.2f%%  bad-2 %.2f%%  bad-3 %.2f%%  D1 %.2f%%  EPE %.3f px"
          % error_stats(disp, gt, min_disparity))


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


@dataclass
class ThreeDOptions:
    """The 3D outputs and the calibration they need."""
    depth: str
    pointcloud: str
    calib: StereoCalibration = None   # read when --calib or -e is given
    rectifier: StereoRectifier = None  # with -i: the raw views are rectified first


def read_three_d_options(args):
    """The calibration flags, read (and printed); a SampleError if --depth or --pointcloud is
    asked for without a calibration."""
    o = ThreeDOptions(args.depth, args.pointcloud)
    if not (args.calib or args.i or args.e):
        if o.depth or o.pointcloud:
            raise SampleError("--depth and --pointcloud need the calibration: --calib=FILE or -e=extrinsics.yml")
        return o
    c = o.calib = load_calibration(args.calib, args.i, args.e, args.calib_unit)
    unit = " (%.6g m)" % (c.baseline * c.metres_per_unit) if c.metres_per_unit > 0 else " (unit unknown)"
    print("calibration: %s, focal %.2f px, principal point (%.2f, %.2f), doffs %.3f px, baseline %.6g%s"
          % (c.format, c.focal, c.cx, c.cy, c.doffs, c.baseline, unit))
    if args.i:
        print(f"rectifying the views with {args.i} and {args.e} (M1, D1, R1, P1 / M2, D2, R2, P2)")
        o.rectifier = StereoRectifier(read_opencv_rectification(args.i, args.e))
    return o


def output_path(path, frame):
    """The path of an output for a frame: as given for a still pair (frame < 0), else the
    pattern's file for that frame."""
    return path if frame < 0 else format_frame_path(path, frame)


def write_three_d(o, frame, left, disp, min_disparity):
    """The depth and point cloud of one frame (frame < 0: a still pair, whose point count is
    printed)."""
    if not o.depth and not o.pointcloud:
        return
    points = reproject_disparity(disp, o.calib, min_disparity)
    if o.depth:
        write_image(output_path(o.depth, frame), depth_millimetres(points))
    if o.pointcloud:
        write_point_cloud(output_path(o.pointcloud, frame), points, left)
    if frame < 0:
        print(f"3D: {count_points(points)} points of {points.shape[0] * points.shape[1]} pixels")


def write_outputs(args, three_d, frame, left, disp):
    """Every output a frame's flags ask for (frame < 0: a still pair, the paths as given)."""
    if args.disparity:
        write_disparity(output_path(args.disparity, frame), disp, args.min_disparity)
    if args.color:
        write_color(output_path(args.color, frame), disp, args.min_disparity, args.max_disparity)
    write_three_d(three_d, frame, left, disp, args.min_disparity)


def run_video(args, matcher, three_d):
    """One matcher for every frame of --video or of the two sequences; prints the frame rates."""
    if args.gt:
        raise SampleError("--gt is for a still pair, not for video input")
    if args.video and args.left:
        raise SampleError("give either --video=FILE or LEFT RIGHT, not both")
    if not args.video and not (is_frame_pattern(args.left or "") and is_frame_pattern(args.right or "")):
        raise SampleError("two image sequences must both be patterns with one %d (left_%06d.png right_%06d.png)")
    if args.max_frames < 0:
        raise SampleError(f"--max-frames must be 0 (all) or positive, not {args.max_frames}")
    for pattern in (args.disparity, args.color, args.depth, args.pointcloud):
        if pattern:
            format_frame_path(pattern, 0)  # raises on a path that is not a pattern
    source = side_by_side(args.video) if args.video else sequences(args.left, args.right)
    print(f"input: {source.description}")

    def compute(left, right):
        if three_d.rectifier:
            left, right = three_d.rectifier.rectify(left, right)
        return left, matcher.compute(left, right, dtype=np.float32)
    times = run_frames(source, args.max_frames, compute,
                       lambda index, result: write_outputs(args, three_d, index, *result))
    print(f"device: {matcher.getDeviceInfo()}")
    print_frame_times(times)


def run_still(args, matcher, three_d):
    """The pair LEFT RIGHT: its disparity timed after a warm-up, its outputs and evaluation."""
    left, right = cv2.imread(args.left, cv2.IMREAD_COLOR), cv2.imread(args.right, cv2.IMREAD_COLOR)
    if left is None or right is None:
        print(f"cannot read {args.left if left is None else args.right}", file=sys.stderr)
        return 1
    if three_d.rectifier:
        left, right = three_d.rectifier.rectify(left, right)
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
    write_outputs(args, three_d, -1, left, disp)
    if args.gt:
        evaluate(disp, args.gt, args.gt_scale, args.min_disparity)
    return 0


def create_matcher(args):
    matcher = opencv_dt.StereoDTMatcher_create(args.max_disparity, args.min_disparity)
    if args.no_lr:
        matcher.setDisp12MaxDiff(-1)
    if args.cpu:
        matcher.setExecutionMode(opencv_dt.StereoDTMatcher.EXEC_REFERENCE)
    if args.weights:
        matcher.setWeights(args.weights)
        print(f"model: {matcher.getWeightsInfo()}")
    return matcher


def main(argv):
    parser, args = parse_args(argv)
    video_mode = bool(args.video) or is_frame_pattern(args.left or "")
    if not video_mode and (args.left is None or args.right is None):
        parser.print_help()
        return 1
    try:
        matcher = create_matcher(args)
        three_d = read_three_d_options(args)
        if video_mode:
            run_video(args, matcher, three_d)
            return 0
        return run_still(args, matcher, three_d)
    except opencv_dt.error as e:
        print(f"error: {e.err}", file=sys.stderr)
    except SampleError as e:
        print(f"error: {e}", file=sys.stderr)
    except cv2.error as e:
        print(f"error: {str(e).strip()}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
