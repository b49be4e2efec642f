# SPDX-License-Identifier: Apache-2.0
"""Shared data for the tests of the installed opencv_dt package: the bundled pairs of data/ and
the C++ sample (samples/stereo_dt_match.cpp) that the Python results are compared with.

OPENCV_DT_SAMPLE names the sample binary (scripts/test.sh sets it); without it the tests look
for build/samples/stereo_dt_match, the README's build folder, and fail when it is missing.
"""
import json
import os
import subprocess
import sys

import cv2
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "data")
# The Python sample's modules (stereo_calibration, stereo_geometry, frame_source, ground_truth), which the
# tests of its 3D and video flags import; conftest is loaded before any test module.
PY_SAMPLE_DIR = os.path.join(REPO, "samples", "python")
sys.path.insert(0, PY_SAMPLE_DIR)
PY_SAMPLE = os.path.join(PY_SAMPLE_DIR, "stereo_dt_match.py")

with open(os.path.join(DATA, "index.json"), encoding="utf-8") as f:
    PAIRS = json.load(f)


def pair_id(pair):
    return f"{pair['dataset']}/{pair['scene']}"


def pair_by_scene(scene):
    return next(p for p in PAIRS if p["scene"] == scene)


def read_pair(pair, flags=cv2.IMREAD_COLOR):
    """The pair as the C++ sample reads it (IMREAD_COLOR: 3 channels, even for grey files)."""
    left = cv2.imread(os.path.join(DATA, pair["left"]), flags)
    right = cv2.imread(os.path.join(DATA, pair["right"]), flags)
    assert left is not None and right is not None, pair_id(pair)
    return left, right


@pytest.fixture(scope="session")
def cpp_sample():
    path = os.environ.get("OPENCV_DT_SAMPLE", os.path.join(REPO, "build", "samples", "stereo_dt_match"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"the C++ sample {path} is missing: build the project (README) or set "
                    "OPENCV_DT_SAMPLE to build/samples/stereo_dt_match")
    return path


def run(command):
    """Runs a sample; returns its standard output, failing the test with its errors."""
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{command} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def run_sample(command):
    """Runs a sample that may fail; returns (exit status, stdout, stderr)."""
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    return done.returncode, done.stdout, done.stderr


def py_sample(*args):
    """The command line of the Python sample with these arguments."""
    return [sys.executable, PY_SAMPLE, *[str(a) for a in args]]
