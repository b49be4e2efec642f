# SPDX-License-Identifier: Apache-2.0
"""fit_prior.py: the feature prior's set weights compute the documented features, its start is
the classical weights, the coordinate search finds a known optimum, and the search runs end to
end through the library's evaluation on a bundled pair."""
import json
import math
import os

import numpy as np
import pytest
import torch

import fit_prior as fp
from conftest import DATA
from opencv_dt_train.edge_cnn import classical_weights


def _image(seed=4, h=61, w=75):
    return np.random.default_rng(seed).integers(0, 256, size=(h, w, 3), dtype=np.uint8)


def test_start_is_exactly_the_classical_weights():
    img = _image()
    wh, wv = fp.feature_model(fp.START)(torch.from_numpy(img).unsqueeze(0))
    ch, cv = classical_weights(img)
    assert torch.allclose(wh[0], ch, rtol=1e-5, atol=0) and torch.allclose(wv[0], cv, rtol=1e-5, atol=0)


def test_logits_are_the_documented_feature_sums():
    img = _image()
    x = fp.feature_model(fp.START).input_tensor(torch.from_numpy(img).unsqueeze(0))
    gray = x.mean(1)[0]
    gx = (gray[:, 2:] - gray[:, :-2]) / 2 * fp.GRAD_GAIN  # at the inner columns
    gy = (gray[2:, :] - gray[:-2, :]) / 2 * fp.GRAD_GAIN
    p = dict(fp.START, s_hor=0.5, s_vert=1.5, w_edge=0.7, w_bright=-0.4)
    z = fp.feature_model(p).logits(x)[0]
    z_h = math.log(0.5 / 1.5) + 0.7 * gx.abs() - 0.4 * gray[:, 1:-1]
    z_v = math.log(1.5 / 0.5) + 0.7 * gy.abs() - 0.4 * gray[1:-1, :]
    assert torch.allclose(z[0, :, 1:-1], z_h, atol=1e-5)
    assert torch.allclose(z[1, 1:-1, :], z_v, atol=1e-5)
    # texture at 1/16: constant on a flat image, larger on a textured one
    flat = torch.zeros_like(x)
    tex = fp.feature_model(dict(fp.START, w_tex4=1.0))
    base = math.log(1.0)
    assert torch.allclose(tex.logits(flat)[0], torch.full_like(z, base), atol=1e-6)
    assert float(tex.logits(x)[0].mean()) > base + 0.5


def test_coordinate_search_finds_a_known_optimum():
    target = dict(fp.START, s_hor=0.6, w_tex2=-1.5, sigma_color=40.0)

    def score(p):
        return sum((math.log(p[k] / target[k]) if k in fp.LOG_PARAMS else p[k] - target[k]) ** 2
                   for k in p)

    best, value = fp.coordinate_search(score, fp.START, fp.ROUNDS + ((1.05, 0.125),))
    assert value < 0.02
    assert abs(best["w_tex2"] + 1.5) <= 0.125 and abs(best["s_hor"] / 0.6 - 1) < 0.1


def test_fit_runs_through_the_library_and_exports(tmp_path):
    binary = os.environ.get("OPENCV_DT_EVAL")
    if not binary:
        pytest.fail("OPENCV_DT_EVAL (the stereo_dt_eval binary) is not set")
    out, model = tmp_path / "run", tmp_path / "m.safetensors"
    rc = fp.main(["--eval", binary, "--data", DATA, "--indoor", "middlebury2001/tsukuba",
                  "--driving", "", "--out", str(out), "--rounds", "0", "--export", str(model)])
    assert rc == 0 and model.exists()
    best = json.load(open(out / "best.json"))
    assert best["objective"] == pytest.approx(1.0)  # the start is the classical weights
    with pytest.raises(SystemExit, match="not found"):
        fp.main(["--eval", binary, "--data", DATA, "--indoor", "middlebury2001/nowhere",
                 "--out", str(out)])


def test_coordinate_search_stops_at_the_evaluation_budget():
    calls = []

    def score(p):
        calls.append(p)
        return abs(p["w_edge"] - 3.0)

    best, value = fp.coordinate_search(score, fp.START, fp.ROUNDS, max_evals=12)
    assert len(calls) == 12
    assert value == min(score(p) for p in calls[:12])
    assert best == min(calls[:12], key=lambda p: abs(p["w_edge"] - 3.0))
