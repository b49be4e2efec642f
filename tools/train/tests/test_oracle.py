# SPDX-License-Identifier: Apache-2.0
"""Oracle exponents (opencv_dt_train/oracle.py): a fit to a view's own GT lowers its
winner-takes-all error; distillation moves a prior network toward a target map; the trainer's
--distill-steps runs both and caches the fits."""
import json
import os

import numpy as np
import torch

import train
from conftest import DATA
from opencv_dt_train import cost_volume as cv
from opencv_dt_train import oracle
from opencv_dt_train import pipeline as pl
from opencv_dt_train.edge_cnn import (CnnConfig, EdgeCnn, classical_weights, exponents_from_logits,
                                      half_size, prior_weights)
from test_training import tsukuba_crop


def test_zero_logits_are_exponent_one_and_the_classical_weights():
    rng = np.random.default_rng(2)
    img = rng.integers(0, 256, size=(9, 14, 3), dtype=np.uint8)
    s = exponents_from_logits(torch.zeros(1, 2, *half_size(9, 14)), (9, 14), 2.0)
    assert s.shape == (1, 2, 9, 14) and torch.equal(s, torch.ones_like(s))
    wh, wv = prior_weights(torch.from_numpy(img)[None], s, 60.0, 60.0)
    ch, cv_ = classical_weights(img)
    assert torch.allclose(wh[0], ch, rtol=1e-6) and torch.allclose(wv[0], cv_, rtol=1e-6)


def test_fit_lowers_the_winner_takes_all_error_of_its_view():
    left, right, gt = tsukuba_crop(x=61, y=141, w=95, h=71)  # odd sizes: half-size rounding
    vol = cv.cost_volume(left, right, 16)
    img, g = pl.to_tensor(left), pl.to_tensor(gt)
    before = pl.errors(pl.wta(pl.aggregate_with(classical_weights(left), vol)), g)
    seen = []
    s = oracle.fit_exponents(img, vol, g, steps=40, log=lambda i, e: seen.append((i, e)))
    assert s.shape == (2, 71, 95) and s.dtype == np.float32
    assert 0.0 < float(s.min()) and float(s.max()) < 2.0 and float(s.std()) > 0.01
    wh, wv = prior_weights(img[None], torch.from_numpy(s)[None], 60.0, 60.0)
    after = pl.errors(pl.wta(pl.aggregate_with((wh[0], wv[0]), vol)), g)
    assert before > 3.0, before            # the crop has errors to fix
    assert after < 0.6 * before, (before, after)  # measured 8.87 -> 4.08 %
    assert [i for i, _ in seen] == [0, 40] and abs(seen[0][1] - before) < 1e-9
    assert abs(seen[-1][1] - after) < 1e-9


def test_distillation_moves_the_network_toward_the_target():
    torch.manual_seed(0)
    left, _, _ = tsukuba_crop()
    model = EdgeCnn(CnnConfig(layers=[1, 1], widths=[4, 8], prior="classical", sigma=2.0))
    target = torch.ones(2, 48, 64)
    target[0, :, 32:] = 1.6          # smooth less on the right half, more on the left
    target[1, :, :32] = 0.5
    opt = torch.optim.Adam(model.parameters(), lr=1e-2)
    img = pl.to_tensor(left)
    losses = []
    for _ in range(60):
        opt.zero_grad()
        loss = oracle.distill_loss(model, img, target)
        loss.backward()
        opt.step()
        losses.append(float(loss))
    assert losses[-1] < 0.3 * losses[0], losses


def test_trainer_distills_and_caches_the_oracle_fits(tmp_path):
    out = tmp_path / "run"
    args = ["--data", DATA, "--out", str(out), "--train", "middlebury2001/map", "--val",
            "middlebury2001/tsukuba", "--layers", "1,1", "--widths", "4,8", "--prior", "classical",
            "--crop", "64x48", "--batch", "1", "--threads", "1", "--oracle-steps", "2",
            "--distill-steps", "3", "--steps", "0"]
    assert train.main(args) == 0
    cached = sorted(os.listdir(out / "oracle"))
    assert len(cached) == 2 and all(c.startswith("middlebury2001_map") for c in cached)  # + mirrored
    ck = torch.load(out / "best.pt")
    assert ck["step"] == 0 and ck["history"][0]["distill"] == 3
    assert "middlebury2001/tsukuba" in ck["history"][0]["val"]
    # A second run reads the cache instead of fitting again (a changed file is what it loads).
    path = out / "oracle" / cached[0]
    np.save(path, np.full_like(np.load(path), 1.25))
    assert train.main(args) == 0
    assert float(np.load(path).mean()) == 1.25
    weights = str(tmp_path / "m.safetensors")
    assert train.main(["--out", str(out), "--export", weights]) == 0
    from opencv_dt_train import safetensors_io as st
    _, meta = st.read(weights)
    assert meta["distill_steps"] == "3" and meta["prior"] == "classical"
    assert meta["loss"] == "MSE to oracle exponents (3 steps)"
    assert meta["warmup_steps"] == "0"  # a prior model has no warm start
    assert json.loads(meta["val_error_percent"])  # the step-0 record's validation


def test_distillation_needs_a_prior_model(tmp_path):
    args = ["--data", DATA, "--out", str(tmp_path / "run"), "--train", "middlebury2001/map",
            "--val", "middlebury2001/tsukuba", "--layers", "1", "--widths", "4", "--crop", "64x48",
            "--warmup-steps", "0", "--distill-steps", "1", "--steps", "0", "--threads", "1",
            "--prior", ""]
    try:
        train.main(args)
    except SystemExit as e:
        assert "prior" in str(e)
    else:
        raise AssertionError("a non-prior model was distilled")
