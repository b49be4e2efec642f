# SPDX-License-Identifier: Apache-2.0
"""What compute() leaves besides the disparity: the confidence map (setConfidenceEnabled) and the
right view's disparity (getRightDisparity), as the C++ methods of the same names give them."""
import os

import cv2
import numpy as np
import pytest

import opencv_dt
from conftest import DATA, pair_by_scene, read_pair

# venus (Middlebury 2001): a GT for both views, integer disparities x8.
VENUS = pair_by_scene("venus")


def venus_gt(key):
    stored = cv2.imread(os.path.join(DATA, VENUS[key]), cv2.IMREAD_UNCHANGED)
    return stored.astype(np.float32) / VENUS["gt_scale"]


def venus_matcher(**flags):
    matcher = opencv_dt.StereoDTMatcher_create(VENUS["ndisp_suggested"])
    for name, value in flags.items():
        getattr(matcher, "set" + name)(value)
    return matcher


def test_confidence_is_off_by_default_and_raises_until_computed():
    matcher = venus_matcher()
    assert matcher.getConfidenceEnabled() is False
    with pytest.raises(opencv_dt.error, match="setConfidenceEnabled"):
        matcher.getConfidenceMap()
    matcher.setConfidenceEnabled(True)
    assert matcher.getConfidenceEnabled() is True
    with pytest.raises(opencv_dt.error, match="compute"):
        matcher.getConfidenceMap()


def test_confidence_ranks_the_errors_on_venus():
    left, right = read_pair(VENUS)
    matcher = venus_matcher(ConfidenceEnabled=True)
    disparity = matcher.compute(left, right, dtype=np.float32)
    confidence = matcher.getConfidenceMap()
    assert confidence.dtype == np.float32 and confidence.shape == left.shape[:2]
    assert confidence.min() >= 0.0 and confidence.max() <= 1.0
    # The disparity is the one computed without the confidence.
    assert np.array_equal(disparity, venus_matcher().compute(left, right, dtype=np.float32))
    bad = np.abs(disparity - venus_gt("gt")) > 2.0
    confident = confidence >= np.median(confidence)
    # The criterion (#17): the most confident half errs at most half as often as all.
    assert bad[confident].mean() <= 0.5 * bad.mean(), (bad[confident].mean(), bad.mean())


def test_right_disparity_follows_opencv_right_matchers():
    left, right = read_pair(VENUS)
    matcher = venus_matcher()
    with pytest.raises(opencv_dt.error, match="compute"):
        matcher.getRightDisparity()
    matcher.compute(left, right)
    right16 = matcher.getRightDisparity()
    right32 = matcher.getRightDisparity(dtype=np.float32)
    assert right16.dtype == np.int16 and right32.dtype == np.float32
    assert right16.shape == right32.shape == left.shape[:2]
    # Negative like ximgproc's right matchers, x16 in int16, and right-view GT within 2 px on
    # nearly every pixel (the C++ test measures 4.39 % bad-2 against the right GT).
    assert np.array_equal(np.round(right32 * 16).astype(np.int16), right16)
    assert (right32 <= 0).all()
    assert (np.abs(-right32 - venus_gt("gt_right")) > 2.0).mean() < 0.06


def test_right_disparity_needs_the_left_right_check():
    left, right = read_pair(VENUS)
    matcher = venus_matcher(Disp12MaxDiff=-1)
    matcher.compute(left, right)
    with pytest.raises(opencv_dt.error, match="disp12MaxDiff"):
        matcher.getRightDisparity()
