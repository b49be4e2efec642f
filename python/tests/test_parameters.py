# SPDX-License-Identifier: Apache-2.0
"""The getters and setters reach the C++ matcher, the weights take every form, the reports of
the last compute() come through, and save()/load() round-trip."""
import os
import pathlib

import cv2
import numpy as np
import pytest

import opencv_dt
from conftest import REPO, pair_by_scene, read_pair

MODEL = os.path.join(REPO, "models", "edge_cnn_small.safetensors")

# (name, the header's default, another valid value)
PARAMETERS = [
    ("MinDisparity", 0, -4), ("NumDisparities", 128, 37), ("BlockSize", 7, 5),
    ("SpeckleWindowSize", 0, 50), ("SpeckleRange", 0, 2), ("Disp12MaxDiff", 1, -1),
    ("Alpha", 0.43, 0.25), ("SigmaSpatial", 60.0, 12.5), ("SigmaColor", 60.0, 7.0),
    ("DTIterations", 1, 3), ("MedianSize", 5, 3), ("Subpixel", True, False),
    ("FillSmoothing", True, False), ("FillSmoothingConfidence", 0.0, 0.1),
    ("ExecutionMode", opencv_dt.StereoDTMatcher.EXEC_AUTO, opencv_dt.StereoDTMatcher.EXEC_REFERENCE),
    ("Profiling", False, True),
]


def test_defaults_are_the_headers():
    matcher = opencv_dt.StereoDTMatcher_create()
    for name, default, _ in PARAMETERS:
        assert getattr(matcher, "get" + name)() == default, name
    assert matcher.getWeightsInfo() == "classical (sigmaSpatial 60, sigmaColor 60)"
    assert matcher.getDefaultName() == "StereoDTMatcher"


@pytest.mark.parametrize("name,default,value", PARAMETERS, ids=[p[0] for p in PARAMETERS])
def test_a_setter_sets_what_its_getter_returns(name, default, value):
    matcher = opencv_dt.StereoDTMatcher_create()
    getattr(matcher, "set" + name)(value)
    got = getattr(matcher, "get" + name)()
    assert got == value and type(got) is type(value)


def test_the_factories_take_the_cpp_arguments():
    m = opencv_dt.StereoDTMatcher_create(64, -8, 5)
    assert (m.getNumDisparities(), m.getMinDisparity(), m.getBlockSize()) == (64, -8, 5)
    m = opencv_dt.StereoDTMatcher.create(numDisparities=32, blockSize=3)
    assert (m.getNumDisparities(), m.getMinDisparity(), m.getBlockSize()) == (32, 0, 3)
    assert opencv_dt.StereoDTMatcher_create is opencv_dt.StereoDTMatcher.create
    m = opencv_dt.StereoDTMatcher_create(48, MODEL)
    assert m.getNumDisparities() == 48 and MODEL in m.getWeightsInfo()
    assert "48" in repr(m) and "StereoDTMatcher" in repr(m)


def test_parameters_reach_the_computation():
    left, right = read_pair(pair_by_scene("venus"))
    matcher = opencv_dt.StereoDTMatcher_create(20)
    default = matcher.compute(left, right)
    matcher.setMedianSize(0)
    assert not np.array_equal(matcher.compute(left, right), default)
    matcher.setMedianSize(5)
    assert np.array_equal(matcher.compute(left, right), default)
    matcher.setDisp12MaxDiff(-1)
    assert not np.array_equal(matcher.compute(left, right), default)
    matcher.setMinDisparity(4)
    assert (matcher.compute(left, right)[:, :4] == 3 * 16).all()  # x < 4 match nothing, no fill


def test_execution_mode_constants():
    cls = opencv_dt.StereoDTMatcher
    assert (cls.EXEC_AUTO, cls.EXEC_REFERENCE, cls.EXEC_OPENCL) == (0, 1, 2)
    assert opencv_dt.StereoDTMatcher_EXEC_AUTO == cls.EXEC_AUTO
    assert opencv_dt.StereoDTMatcher_EXEC_REFERENCE == cls.EXEC_REFERENCE
    assert opencv_dt.StereoDTMatcher_EXEC_OPENCL == cls.EXEC_OPENCL
    matcher = opencv_dt.StereoDTMatcher_create(16)
    matcher.setExecutionMode(cls.EXEC_REFERENCE)
    assert matcher.getDeviceInfo() == "C++ reference (requested by setExecutionMode)"


def test_weights_from_a_path_bytes_or_the_builtin_model_give_one_result():
    left, right = read_pair(pair_by_scene("tsukuba"))
    with open(MODEL, "rb") as f:
        data = f.read()
    matcher = opencv_dt.StereoDTMatcher_create(16)
    classical = matcher.compute(left, right)
    results = []
    builtin = opencv_dt.StereoDTMatcher.builtinWeights()
    for weights, source in ((MODEL, MODEL), (pathlib.Path(MODEL), MODEL), (data, "<memory>"),
                            (bytearray(data), "<memory>"), (memoryview(data), "<memory>"),
                            (builtin, builtin)):
        matcher.setWeights(weights)
        info = matcher.getWeightsInfo()
        assert info.startswith("edge CNN") and info.endswith(f"from '{source}'"), info
        results.append(matcher.compute(left, right))
    for r in results[1:]:
        assert np.array_equal(r, results[0])
    assert not np.array_equal(results[0], classical)
    matcher.setWeights("")
    assert matcher.getWeightsInfo().startswith("classical")
    assert np.array_equal(matcher.compute(left, right), classical)
    assert opencv_dt.StereoDTMatcher.builtinWeights() == "builtin:edge_cnn_small.safetensors"


def test_profiling_reports_the_stages_and_the_device_memory():
    left, right = read_pair(pair_by_scene("venus"))
    matcher = opencv_dt.StereoDTMatcher_create(20)
    assert matcher.getDeviceMemoryUsage() == 0  # nothing computed on OpenCL yet
    assert matcher.getStageTimes() == []
    matcher.setProfiling(True)
    matcher.compute(left, right)
    host, device = matcher.getStageTimes(), matcher.getStageDeviceTimes()
    names = [name for name, _ in host]
    assert "left view: census" in names and "right view: census" in names
    assert all(isinstance(ms, float) and ms >= 0 for _, ms in host)
    assert [name for name, _ in device] == names  # on OpenCL: the same stages, device times
    # At least the cost volume: width x height x numDisparities floats.
    assert matcher.getDeviceMemoryUsage() >= 434 * 383 * 20 * 4


def all_parameters(matcher):
    return {name: getattr(matcher, "get" + name)() for name, _, _ in PARAMETERS if name != "Profiling"}


@pytest.mark.parametrize("ext", ["yml", "xml", "json"])
def test_save_and_load_round_trip(tmp_path, ext):
    matcher = opencv_dt.StereoDTMatcher_create(20, 1, 5)
    for name, _, value in PARAMETERS:
        if name not in ("MinDisparity", "NumDisparities", "BlockSize", "ExecutionMode", "Profiling"):
            getattr(matcher, "set" + name)(value)
    matcher.setWeights(opencv_dt.StereoDTMatcher.builtinWeights())
    matcher.setAlpha(0.3)  # after the model, whose file sets alpha
    path = tmp_path / f"matcher.{ext}"
    matcher.save(path)
    # The file is OpenCV's FileStorage, as cv2 and C++'s Algorithm::load read it.
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    assert fs.getFirstTopLevelNode().getNode("name").string() == "StereoDTMatcher"
    fs.release()
    loaded = opencv_dt.StereoDTMatcher.load(str(path))
    assert all_parameters(loaded) == all_parameters(matcher)
    assert loaded.getWeightsInfo() == matcher.getWeightsInfo()
    left, right = read_pair(pair_by_scene("venus"))
    assert np.array_equal(loaded.compute(left, right), matcher.compute(left, right))
