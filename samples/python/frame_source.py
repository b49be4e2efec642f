# SPDX-License-Identifier: Apache-2.0
"""frame_source: stereo frames from a side-by-side video or from two numbered image sequences,
the frame-numbered output paths of the sample's video mode, and the timed loop over the frames.
The Python twin of samples/frame_source.cpp and samples/frame_loop.cpp.
"""
import os
import re
import time
from dataclasses import dataclass

import cv2
import numpy as np

from sample_error import SampleError

# A printf conversion: %% (a literal %), or flags, width and the conversion letter.
CONVERSION = re.compile(r"%%|%[-0+ #]*[0-9]*(.?)")


def find_conversion(pattern):
    """The match of the pattern's one integer conversion (%d, %06d, %i, %u); None if it has none.
    Raises SampleError on another conversion or on more than one."""
    found = None
    for m in CONVERSION.finditer(pattern):
        if m.group(0) == "%%":
            continue
        if m.group(1) not in ("d", "i", "u"):
            raise SampleError(f"'{pattern}': a frame pattern may hold only integer conversions (%d, %06d; %% for "
                              "a literal %)")
        if found is not None:
            raise SampleError(f"'{pattern}': a frame pattern needs exactly one %d")
        found = m
    return found


def is_frame_pattern(path):
    """True if the path is a printf pattern with one integer conversion (left_%06d.png)."""
    try:
        return find_conversion(path) is not None
    except SampleError:
        return False


def format_frame_path(pattern, index):
    """The pattern with its one integer conversion replaced by the index (%% is a literal %)."""
    if find_conversion(pattern) is None:
        raise SampleError(f"'{pattern}' is not a frame pattern: with video input every output is one file per "
                          "frame, named by a pattern with one %d (e.g. out_%06d.png)")
    return pattern % index


def cannot_read(what, path):
    reason = "not an image or video OpenCV can decode" if os.path.exists(path) else "no such file"
    raise SampleError(f"cannot read {what} {path} ({reason})")


@dataclass
class FrameSource:
    """Left and right BGR frames, in order: `pairs` yields (left, right) of one size."""
    description: str
    pairs: object


def side_by_side(video):
    """A side-by-side video (cv2.VideoCapture: any file FFmpeg reads, or a numbered image sequence
    sbs_%04d.png): the left view is the left half of each frame, the right view the right half."""
    # Checked first: VideoCapture's backends log their own warnings for a missing file.
    first = format_frame_path(video, 0) if is_frame_pattern(video) else video
    if not os.path.isfile(first) and not (is_frame_pattern(video) and os.path.isfile(format_frame_path(video, 1))):
        cannot_read("the video", first)
    capture = cv2.VideoCapture(video, cv2.CAP_ANY)
    if not capture.isOpened():
        cannot_read("the video", video)
    description = f"side-by-side video {video}"
    return FrameSource(description, halves(capture, description))


def halves(capture, description):
    index = 0
    while True:
        ok, frame = capture.read()
        if not ok or frame is None or frame.size == 0:
            return
        width = frame.shape[1]
        if width % 2 != 0:
            raise SampleError(f"{description}: frame {index} is {width} pixels wide; a side-by-side frame must have "
                              "an even width (left half, right half)")
        # Contiguous copies: the halves are strided views.
        yield np.ascontiguousarray(frame[:, :width // 2]), np.ascontiguousarray(frame[:, width // 2:])
        index += 1


def sequences(left_pattern, right_pattern):
    """Two image sequences given as printf patterns, numbered from 0 or, if there is no frame 0,
    from 1 (as cv2.VideoCapture's CAP_IMAGES), up to the first missing number; the two must have
    the same length."""
    first = 0 if os.path.exists(format_frame_path(left_pattern, 0)) else 1
    if not os.path.exists(format_frame_path(left_pattern, first)):
        raise SampleError(f"the sequence {left_pattern} has no frame 0 or 1 "
                          f"({format_frame_path(left_pattern, first)} does not exist)")
    return FrameSource(f"image sequences {left_pattern} and {right_pattern}",
                       sequence_pairs(left_pattern, right_pattern, first))


def sequence_pairs(left_pattern, right_pattern, first):
    number = first
    while True:
        l, r = format_frame_path(left_pattern, number), format_frame_path(right_pattern, number)
        has_left, has_right = os.path.exists(l), os.path.exists(r)
        if not has_left and not has_right:
            return
        if has_left != has_right:
            there, missing = (l, r) if has_left else (r, l)
            raise SampleError(f"the sequences differ in length: {there} exists but {missing} does not")
        left, right = cv2.imread(l, cv2.IMREAD_COLOR), cv2.imread(r, cv2.IMREAD_COLOR)
        if left is None:
            cannot_read("the frame", l)
        if right is None:
            cannot_read("the frame", r)
        if left.shape != right.shape:
            raise SampleError(f"{l} and {r} differ in size")
        yield left, right
        number += 1


@dataclass
class FrameTimes:
    """Times of a run. The first frame is apart: it builds the OpenCL programs and the buffers."""
    frames: int = 0
    first_ms: float = 0.0    # compute() of the first frame
    compute_ms: float = 0.0  # compute() of the frames after the first, summed
    loop_ms: float = 0.0     # the whole loop (read, compute, write) of the frames after the first


def run_frames(source, max_frames, compute, write):
    """Reads every pair (at most max_frames when > 0); calls result = compute(left, right), then
    write(index, result), index counting from 0."""
    times, pairs, loop_start = FrameTimes(), iter(source.pairs), 0.0
    while max_frames <= 0 or times.frames < max_frames:
        if times.frames == 1:
            loop_start = time.perf_counter()  # from the second frame's read on
        pair = next(pairs, None)
        if pair is None:
            break
        start = time.perf_counter()
        result = compute(*pair)
        ms = (time.perf_counter() - start) * 1000
        write(times.frames, result)
        if times.frames == 0:
            times.first_ms = ms
        else:
            times.compute_ms += ms
        times.frames += 1
    if times.frames > 1:
        times.loop_ms = (time.perf_counter() - loop_start) * 1000
    if times.frames == 0:
        raise SampleError(f"{source.description} holds no frame")
    return times


def print_frame_times(t):
    """The frame count and, past the first frame, frames per second of compute() and of the loop."""
    print("frames: %d; first frame compute(): %.1f ms (builds the OpenCL programs)" % (t.frames, t.first_ms))
    if t.frames < 2:
        return
    n = t.frames - 1
    print("frames 2..%d: compute() %.1f ms/frame = %.2f fps; whole loop (read, compute, write) %.1f ms/frame = %.2f fps"
          % (t.frames, t.compute_ms / n, 1000.0 * n / t.compute_ms, t.loop_ms / n, 1000.0 * n / t.loop_ms))
