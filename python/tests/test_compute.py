# SPDX-License-Identifier: Apache-2.0
"""compute(): the Python result is the C++ result (the C++ sample run on the same files), the two
output types agree, and every array layout cv2 and numpy produce gives the result of its
contiguous copy."""
import gc
import os

import cv2
import numpy as np
import pytest

import opencv_dt
from conftest import DATA, PAIRS, pair_by_scene, pair_id, read_pair, run


def as_written_by_the_sample(disparity, min_disparity):
    """The C++ sample's PFM: the float disparity with inf where there is none."""
    out = disparity.copy()
    out[out < min_disparity - 0.5] = np.inf
    return out


def cpp_disparity(cpp_sample, pair, tmp_path, flags=()):
    pfm = tmp_path / "cpp.pfm"
    run([cpp_sample, os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]),
         f"--max-disparity={pair['ndisp_suggested']}", f"--disparity={pfm}", *flags])
    return cv2.imread(str(pfm), cv2.IMREAD_UNCHANGED)


@pytest.mark.parametrize("pair", PAIRS, ids=pair_id)
def test_python_result_is_the_cpp_result_on_every_bundled_pair(pair, cpp_sample, tmp_path):
    expected = cpp_disparity(cpp_sample, pair, tmp_path)
    left, right = read_pair(pair)
    matcher = opencv_dt.StereoDTMatcher_create(pair["ndisp_suggested"])
    got = matcher.compute(left, right, dtype=np.float32)
    assert got.dtype == np.float32 and got.shape == left.shape[:2]
    # With the check and fill on, only the columns x < minDisparity = 0 (none) lack a disparity.
    assert np.isfinite(expected).all()
    assert np.array_equal(as_written_by_the_sample(got, 0), expected)


# The sample's flags and the calls they stand for (samples/stereo_dt_match.cpp).
FLAG_CASES = {
    "cpu": (["--cpu"], lambda m: m.setExecutionMode(opencv_dt.StereoDTMatcher.EXEC_REFERENCE)),
    "no-lr": (["--no-lr"], lambda m: m.setDisp12MaxDiff(-1)),
    "min-disparity": (["--min-disparity=2"], lambda m: m.setMinDisparity(2)),
    "weights": ([f"--weights={opencv_dt.StereoDTMatcher.builtinWeights()}"],
                lambda m: m.setWeights(opencv_dt.StereoDTMatcher.builtinWeights())),
}


@pytest.mark.parametrize("case", FLAG_CASES, ids=str)
def test_python_result_is_the_cpp_result_with_the_samples_flags(case, cpp_sample, tmp_path):
    flags, configure = FLAG_CASES[case]
    pair = pair_by_scene("tsukuba")
    expected = cpp_disparity(cpp_sample, pair, tmp_path, flags)
    left, right = read_pair(pair)
    matcher = opencv_dt.StereoDTMatcher_create(pair["ndisp_suggested"])
    configure(matcher)
    got = matcher.compute(left, right, dtype=np.float32)
    assert np.array_equal(as_written_by_the_sample(got, matcher.getMinDisparity()), expected)


def test_int16_is_the_float32_result_times_16_like_cv2():
    left, right = read_pair(pair_by_scene("teddy"))
    matcher = opencv_dt.StereoDTMatcher_create(60, 3)
    matcher.setDisp12MaxDiff(-1)  # no fill: the columns x < 3, which match nothing, stay invalid
    d16 = matcher.compute(left, right)
    d32 = matcher.compute(left, right, dtype=np.float32)
    assert d16.dtype == np.int16 and d32.dtype == np.float32
    assert np.array_equal(d16, np.rint(d32 * 16).astype(np.int16))
    invalid = d32 == 2  # minDisparity - 1
    assert invalid[:, :3].all() and (d16[invalid] == 2 * 16).all()
    assert np.array_equal(matcher.compute(left, right, dtype="int16"), d16)
    assert np.array_equal(matcher.compute(left, right, dtype=np.dtype(np.float32)), d32)


def test_the_result_owns_its_memory():
    left, right = read_pair(pair_by_scene("venus"))
    matcher = opencv_dt.StereoDTMatcher_create(20)
    first = matcher.compute(left, right)
    kept = first.copy()
    matcher.compute(right, left)  # the matcher's buffers now hold another frame
    del matcher
    gc.collect()
    assert np.array_equal(first, kept)
    assert first.flags.writeable and first.flags.c_contiguous


def layouts(image):
    """Views of `image` that are not C-contiguous, with the contiguous array each stands for."""
    yield "roi slice", image[17:-11, 23:-9]  # a cv::Mat ROI: used in place
    yield "every other pixel", image[::2, ::2]
    yield "flipped rows", image[::-1]
    yield "fortran order", np.asfortranarray(image)
    yield "planar channels", np.moveaxis(np.ascontiguousarray(np.moveaxis(image, 2, 0)), 0, 2)
    yield "blue channel", image[:, :, 0]
    read_only = image.copy()
    read_only.setflags(write=False)
    yield "read-only", read_only


@pytest.mark.parametrize("layout", [name for name, _ in layouts(np.zeros((40, 40, 3), np.uint8))])
def test_every_layout_gives_the_result_of_its_contiguous_copy(layout):
    left, right = read_pair(pair_by_scene("cones"))
    view_l = dict(layouts(left))[layout]
    view_r = dict(layouts(right))[layout]
    assert not (view_l.flags.c_contiguous and view_l.flags.writeable)
    before = view_l.copy()
    matcher = opencv_dt.StereoDTMatcher_create(48)
    got = matcher.compute(view_l, view_r, dtype=np.float32)
    expected = matcher.compute(np.ascontiguousarray(view_l), np.ascontiguousarray(view_r),
                               dtype=np.float32)
    assert got.shape == view_l.shape[:2]
    assert np.array_equal(got, expected)
    assert np.array_equal(view_l, before)  # the input is only read


def test_grey_hxw_and_hxwx1_are_the_same_image():
    left, right = read_pair(pair_by_scene("map"), cv2.IMREAD_GRAYSCALE)
    assert left.ndim == 2
    matcher = opencv_dt.StereoDTMatcher_create(30)
    expected = matcher.compute(left, right)
    assert np.array_equal(matcher.compute(left[:, :, None], right[:, :, None]), expected)
