# SPDX-License-Identifier: Apache-2.0
"""Every bad input raises its exception, with a message that says what is wrong and what is
expected; the matcher is unchanged afterwards and still works."""
import numpy as np
import pytest

import opencv_dt

GOOD = np.full((40, 64, 3), 128, np.uint8)

# (the bad image, the exception, a regular expression its message matches; {side} = left/right)
BAD_IMAGES = {
    "None": (None, TypeError, r"the {side} image is None; expected a numpy.ndarray \(cv2.imread "
                              r"returns None when it cannot read the file\)"),
    "list": ([[1, 2], [3, 4]], TypeError, r"the {side} image is a list; expected a numpy.ndarray of "
                                          r"dtype uint8, HxW or HxWx3 \(BGR\)"),
    "float32": (GOOD.astype(np.float32), TypeError, r"the {side} image has dtype float32; expected uint8"),
    "uint16": (GOOD.astype(np.uint16), TypeError, r"the {side} image has dtype uint16; expected uint8"),
    "bool": (GOOD > 0, TypeError, r"the {side} image has dtype bool; expected uint8"),
    "1-D": (np.zeros(64, np.uint8), ValueError,
            r"the {side} image has shape \(64,\); expected HxW \(grey\) or HxWx3 \(BGR\)$"),
    "BGRA": (np.zeros((40, 64, 4), np.uint8), ValueError,
             r"the {side} image has shape \(40, 64, 4\); expected HxW \(grey\) or HxWx3 \(BGR\); "
             r"convert BGRA with cv2.cvtColor\(image, cv2.COLOR_BGRA2BGR\)"),
    "2 channels": (np.zeros((40, 64, 2), np.uint8), ValueError, r"the {side} image has shape \(40, 64, 2\)"),
    "4-D": (np.zeros((1, 40, 64, 3), np.uint8), ValueError, r"the {side} image has shape \(1, 40, 64, 3\)"),
    "empty": (np.zeros((0, 64), np.uint8), ValueError, r"the {side} image is empty \(shape \(0, 64\)\)"),
}


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("case", BAD_IMAGES, ids=str)
def test_a_bad_image_raises_its_exception(case, side):
    image, exception, message = BAD_IMAGES[case]
    matcher = opencv_dt.StereoDTMatcher_create(16)
    args = (image, GOOD) if side == "left" else (GOOD, image)
    with pytest.raises(exception, match="^StereoDTMatcher.compute: " + message.format(side=side)):
        matcher.compute(*args)
    assert matcher.compute(GOOD, GOOD).shape == (40, 64)  # nothing broke


# Checks the library makes (written once, in C++): opencv_dt.error with its message and code.
LIBRARY_CHECKS = {
    "sizes": (GOOD, GOOD[:, :63], 16, -209,
              r"StereoDTMatcher::compute: the left image is 64x40 and the right 63x40; both must "
              r"have the same size"),
    "types": (GOOD, GOOD[:, :, 0], 16, -205,
              r"StereoDTMatcher::compute: the left image is CV_8UC3 and the right CV_8UC1; both "
              r"must have the same type \(CV_8UC1 or CV_8UC3\)"),
    "range": (GOOD, GOOD, 64, -211,
              r"StereoDTMatcher::compute: numDisparities = 64 must be smaller than the image width 64"),
}


@pytest.mark.parametrize("case", LIBRARY_CHECKS, ids=str)
def test_the_librarys_checks_raise_opencv_dt_error(case):
    left, right, num_disparities, code, message = LIBRARY_CHECKS[case]
    matcher = opencv_dt.StereoDTMatcher_create(num_disparities)
    with pytest.raises(opencv_dt.error, match=message) as raised:
        matcher.compute(left, right)
    e = raised.value
    assert isinstance(e, RuntimeError)
    assert e.code == code and e.func and e.file.endswith("matcher.cpp")
    assert e.line > 0
    assert e.err.startswith("StereoDTMatcher::compute: ")  # the library's message alone
    assert e.err in str(e)  # str() is OpenCV's full message, like cv2.error


def test_a_bad_dtype_raises():
    matcher = opencv_dt.StereoDTMatcher_create(16)
    with pytest.raises(ValueError, match=r"dtype=uint8; expected numpy.int16 \(disparity \* 16, like "
                                         r"cv2.StereoSGBM\) or numpy.float32 \(disparity in pixels\)"):
        matcher.compute(GOOD, GOOD, dtype=np.uint8)
    with pytest.raises(TypeError, match=r"dtype='no such type' is not a numpy dtype; expected "
                                        r"numpy.int16 or numpy.float32"):
        matcher.compute(GOOD, GOOD, dtype="no such type")
    with pytest.raises(TypeError, match="incompatible function arguments"):
        matcher.compute(GOOD, GOOD, np.float32)  # dtype is keyword-only: cv2's third is an output


# (setter, bad value, message): the library's checked setters, through Python.
BAD_VALUES = [
    ("setNumDisparities", 0, r"numDisparities = 0 is out of range; expected 1..4094"),
    ("setMinDisparity", 5000, r"minDisparity = 5000 is out of range; expected \[-2047, 2047\]"),
    ("setBlockSize", 4, r"blockSize \(census window\) = 4; expected an odd size 3, 5 or 7"),
    ("setSpeckleWindowSize", -1, r"speckleWindowSize = -1; expected >= 0 \(0 = off\)"),
    ("setSpeckleRange", -2, r"speckleRange = -2; expected 0\.\.134217727"),
    ("setAlpha", 1.5, r"alpha = 1.5; expected a value in \[0, 1\]"),
    ("setSigmaSpatial", 0.0, r"sigmaSpatial = 0; expected a value in \[1e-06, 1e\+06\]"),
    ("setSigmaColor", float("inf"), r"sigmaColor = inf; expected a value in \[1e-06, 1e\+06\]"),
    ("setDTIterations", 17, r"DT iterations = 17; expected 1..16"),
    ("setMedianSize", 4, r"median size = 4; expected 0 or 1 \(off\), 3 or 5"),
    ("setExecutionMode", 3, r"execution mode = 3; expected EXEC_AUTO \(0\), EXEC_REFERENCE \(1\) or "
                            r"EXEC_OPENCL \(2\)"),
]


@pytest.mark.parametrize("setter,value,message", BAD_VALUES, ids=[b[0] for b in BAD_VALUES])
def test_a_value_out_of_range_raises_and_changes_nothing(setter, value, message):
    matcher = opencv_dt.StereoDTMatcher_create(16)
    getter = getattr(matcher, "g" + setter[1:])
    before = getter()
    with pytest.raises(opencv_dt.error, match="StereoDTMatcher: " + message):
        getattr(matcher, setter)(value)
    assert getter() == before


@pytest.mark.parametrize("setter,value", [("setAlpha", "0.5"), ("setNumDisparities", 1.5),
                                          ("setSubpixel", "yes"), ("setMedianSize", None),
                                          ("setWeights", 123)])
def test_a_value_of_the_wrong_type_raises_type_error(setter, value):
    matcher = opencv_dt.StereoDTMatcher_create(16)
    with pytest.raises(TypeError, match=setter + r"\(\): incompatible function arguments"):
        getattr(matcher, setter)(value)


def test_bad_factory_arguments_raise():
    with pytest.raises(opencv_dt.error, match="numDisparities = 0 is out of range"):
        opencv_dt.StereoDTMatcher_create(0)
    with pytest.raises(opencv_dt.error, match=r"blockSize \(census window\) = 9"):
        opencv_dt.StereoDTMatcher.create(64, 0, 9)
    with pytest.raises(TypeError, match="No constructor defined"):
        opencv_dt.StereoDTMatcher()


def test_bad_weights_raise_and_keep_the_weights(tmp_path):
    matcher = opencv_dt.StereoDTMatcher_create(16)
    before = matcher.getWeightsInfo()
    missing = tmp_path / "missing.safetensors"
    with pytest.raises(opencv_dt.error, match=str(missing)):
        matcher.setWeights(missing)
    with pytest.raises(opencv_dt.error, match="<memory>"):
        matcher.setWeights(b"not a safetensors file")
    with pytest.raises(opencv_dt.error, match=r"'builtin:nope' is not a built-in model; this library "
                                              r"has 'builtin:"):
        matcher.setWeights("builtin:nope")
    with pytest.raises(opencv_dt.error, match=str(missing)):
        opencv_dt.StereoDTMatcher_create(16, str(missing))
    assert matcher.getWeightsInfo() == before


def test_bad_files_for_load_and_save_raise(tmp_path):
    missing = tmp_path / "missing.yml"
    with pytest.raises(opencv_dt.error, match=f"StereoDTMatcher.load: cannot open '{missing}' for reading"):
        opencv_dt.StereoDTMatcher.load(missing)
    empty = tmp_path / "empty.yml"
    empty.write_text("%YAML:1.0\n---\n")
    with pytest.raises(opencv_dt.error, match=f"StereoDTMatcher.load: '{empty}' holds no matcher"):
        opencv_dt.StereoDTMatcher.load(empty)
    other = tmp_path / "other.yml"
    other.write_text("%YAML:1.0\n---\nStereoSGBM:\n  name: StereoMatcher.SGBM\n")
    with pytest.raises(opencv_dt.error, match=r"the node holds 'StereoMatcher.SGBM', expected "
                                              r"'StereoDTMatcher'"):
        opencv_dt.StereoDTMatcher.load(other)
    bad_alpha = tmp_path / "bad_alpha.yml"
    bad_alpha.write_text("%YAML:1.0\n---\nStereoDTMatcher:\n  alpha: 2.\n")
    with pytest.raises(opencv_dt.error, match=r"alpha = 2; expected a value in \[0, 1\]"):
        opencv_dt.StereoDTMatcher.load(bad_alpha)
    unwritable = tmp_path / "no such folder" / "m.yml"
    with pytest.raises(opencv_dt.error, match=f"StereoDTMatcher.save: cannot open '{unwritable}' for writing"):
        opencv_dt.StereoDTMatcher_create(16).save(unwritable)
