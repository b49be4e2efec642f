# SPDX-License-Identifier: Apache-2.0
"""Export writes the library's weights format; the library (the sample program) loads it."""
import os
import subprocess

import numpy as np
import pytest
import torch

from conftest import DATA
from opencv_dt_train import safetensors_io as st
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn
from opencv_dt_train.export import export_model, load_model


def make(tmp_path):
    torch.manual_seed(3)
    m = EdgeCnn(CnnConfig(layers=[1, 2, 1], widths=[4, 6, 8]))
    path = str(tmp_path / "m.safetensors")
    export_model(path, m, alpha=0.3, census_window=5, temperature=50.0)
    return m, path


def test_export_round_trips_tensors_and_metadata(tmp_path):
    m, path = make(tmp_path)
    tensors, meta = st.read(path)
    assert set(tensors) == set(m.state_dict())
    for k, v in m.state_dict().items():
        assert np.array_equal(tensors[k], v.numpy()), k
    assert meta["format"] == "opencv_dt.edge_cnn" and meta["format_version"] == "1"
    assert (meta["alpha"], meta["census_window"], meta["temperature"]) == ("0.3", "5", "50")
    back, _ = load_model(path)
    x = torch.randint(0, 256, (1, 21, 30, 3), dtype=torch.uint8)
    assert all(torch.equal(a, b) for a, b in zip(back(x), m(x)))


def sample():
    exe = os.environ.get("OPENCV_DT_SAMPLE")
    if not exe:
        pytest.fail("OPENCV_DT_SAMPLE must name the built stereo_dt_match (ctest sets it)")
    return exe


def run_sample(weights, tmp_path):
    left = os.path.join(DATA, "middlebury2001", "tsukuba", "left.png")
    right = os.path.join(DATA, "middlebury2001", "tsukuba", "right.png")
    return subprocess.run([sample(), left, right, "--max-disparity=16", f"--weights={weights}",
                           f"--disparity={tmp_path / 'd.pfm'}"], capture_output=True, text=True)


def test_library_loads_the_export(tmp_path):
    m, path = make(tmp_path)
    r = run_sample(path, tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert m.cfg.architecture in r.stdout + r.stderr
    assert os.path.getsize(tmp_path / "d.pfm") > 384 * 288 * 4


def test_library_rejects_a_truncated_export(tmp_path):
    _, path = make(tmp_path)
    data = open(path, "rb").read()
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(data[:-100])
    r = run_sample(str(bad), tmp_path)
    assert r.returncode != 0
    assert "bad.safetensors" in r.stdout + r.stderr
