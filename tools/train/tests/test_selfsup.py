# SPDX-License-Identifier: Apache-2.0
"""The photometric self-supervision (opencv_dt_train/selfsup.py): its soft disparity, warp and
loss find a known shift, overlapping pictures are left out, and training steps on a pair without
GT lower the loss and reach the CNN."""
import json
import random

import numpy as np
import pytest
import torch
from PIL import Image

from opencv_dt_train import cost_volume as cv
from opencv_dt_train import pipeline as pl
from opencv_dt_train import selfsup
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn
from test_training import tsukuba_crop


def shifted_pair(shift=5, h=24, w=40, seed=0):
    """A random textured left image and a right image that is it moved `shift` px to the left:
    left(x) = right(x - shift), the disparity is `shift` everywhere it is defined."""
    rng = np.random.default_rng(seed)
    wide = rng.integers(0, 256, size=(h, w + shift, 3), dtype=np.uint8)
    return wide[:, :w].copy(), wide[:, shift:].copy()


def test_soft_disparity_of_a_sharp_minimum_is_its_disparity():
    agg = torch.ones(8, 3, 10)
    agg[5] = 0.0
    d = selfsup.soft_disparity(agg, 100.0, margin=8)
    assert torch.allclose(d, torch.full((3, 10), 5.0), atol=1e-3)
    # Without a margin, x - d < 0 is excluded: at x = 2 only d <= 2 remain, all of cost 1.
    d0 = selfsup.soft_disparity(agg, 100.0, margin=0)
    assert abs(float(d0[0, 2]) - 1.0) < 1e-4           # mean of 0, 1, 2
    assert abs(float(d0[0, 9]) - 5.0) < 1e-3


def test_warp_by_an_integer_disparity_moves_the_image():
    right = torch.arange(2 * 4 * 12, dtype=torch.float32).view(2, 4, 12)
    disp = torch.full((4, 9), 2.0)
    out = selfsup.warp(right, disp, margin=3)          # x + 3 - 2 = x + 1
    assert torch.allclose(out, right[:, :, 1:10])
    half = selfsup.warp(right, torch.full((4, 9), 2.5), margin=3)
    assert torch.allclose(half, 0.5 * (right[:, :, 0:9] + right[:, :, 1:10]))


def test_photometric_loss_is_lowest_at_the_true_disparity():
    left, right = shifted_pair(shift=5)
    losses = {}
    for d in (3, 5, 7):
        agg = torch.ones(10, *left.shape[:2])
        agg[d] = 0.0
        losses[d] = selfsup.photometric_loss(left, right, 0, agg, 100.0, trim=0.2)[1]
    assert losses[5] < 0.2 * min(losses[3], losses[7]), losses


def test_smoothness_prefers_a_constant_disparity():
    img = torch.rand(3, 10, 12)
    flat = torch.full((10, 12), 4.0)
    noisy = flat + torch.rand(10, 12)
    assert float(selfsup.smoothness(flat, img)) == 0.0
    assert float(selfsup.smoothness(noisy, img)) > 0.01


def test_pair_ndisp_is_a_bounded_multiple_of_8():
    assert selfsup.pair_ndisp(50.9, 2) == 40              # 1.5 * 25.45 = 38.2 -> 40
    assert selfsup.pair_ndisp(1.0, 1) == 16
    assert selfsup.pair_ndisp(400.0, 1) == 128


def test_drop_overlaps_finds_the_same_picture_at_another_size():
    left = tsukuba_crop(w=96, h=64)[0]
    other = tsukuba_crop(x=10, y=10, w=96, h=64)[0]
    small = left[::2, ::2].copy()
    pairs = [selfsup.Pair("a", small, small, 16), selfsup.Pair("b", np.zeros_like(left),
                                                                 left, 16)]
    kept, dropped = selfsup.drop_overlaps(pairs, [left])
    assert dropped == ["a"] and [p.name for p in kept] == ["b"]
    assert not selfsup.same_picture(left, other)
    assert not selfsup.same_picture(left, np.ascontiguousarray(left[:, :48]))  # other shape


def test_load_unlabeled_downscales_and_sets_the_range(tmp_path):
    left, right = shifted_pair(shift=4, h=30, w=50)
    Image.fromarray(left[:, :, ::-1]).save(tmp_path / "l.png")
    Image.fromarray(right[:, :, ::-1]).save(tmp_path / "r.png")
    (tmp_path / "index.json").write_text(json.dumps(
        [{"scene": "s", "left": "l.png", "right": "r.png", "p95_dx_px": 40.0}]))
    (p,) = selfsup.load_unlabeled(str(tmp_path), max_width=30)
    assert p.name == "unlabeled/s" and p.left.shape == (15, 25, 3)   # factor 2
    assert p.ndisp == 32                                               # 1.5 * 20 -> 32
    bad = tmp_path / "bad"
    bad.mkdir()
    Image.fromarray(left).save(bad / "l.png")
    Image.fromarray(right[:, :-1]).save(bad / "r.png")
    (bad / "index.json").write_text(json.dumps(
        [{"scene": "t", "left": "l.png", "right": "r.png", "p95_dx_px": 4.0}]))
    with pytest.raises(ValueError, match="differ"):
        selfsup.load_unlabeled(str(bad))
    (bad / "index.json").write_text(json.dumps([{"scene": "t", "left": "l.png", "right": "r.png"}]))
    with pytest.raises(ValueError, match="'t' lacks p95_dx_px"):
        selfsup.load_unlabeled(str(bad))


def test_crop_keeps_the_whole_pairs_costs_and_the_right_margin():
    left, right, _ = tsukuba_crop(w=80, h=40)
    pair = selfsup.Pair("t", left, right, 16)
    img, vol, right_wide, margin = selfsup.crop(pair, 48, 24, random.Random(3), 0.43, 7)
    full = cv.cost_volume(left, right, 16)
    # find where the crop came from by its pixels
    hits = [(y, x) for y in range(0, 17) for x in range(0, 33)
            if np.array_equal(left[y:y + 24, x:x + 48], img)]
    (y0, x0), = hits
    assert margin == min(x0, 16)
    assert torch.equal(vol, full[:, y0:y0 + 24, x0:x0 + 48])
    assert np.array_equal(right_wide, right[y0:y0 + 24, x0 - margin:x0 + 48])


def test_photometric_steps_lower_the_loss_and_reach_the_cnn():
    torch.manual_seed(0)
    left, right, _ = tsukuba_crop(w=72, h=48)
    pair = selfsup.Pair("t", left, right, 16)
    model = EdgeCnn(CnnConfig(layers=[1, 1], widths=[4, 8], sigma=2.0, prior="classical"))
    opt = torch.optim.Adam(model.parameters(), lr=5e-2)
    img, vol, right_wide, margin = selfsup.crop(pair, 72, 48, random.Random(0), 0.43, 7)
    losses = []
    for _ in range(15):
        opt.zero_grad()
        agg, _, _ = pl.aggregate(model, pl.to_tensor(img), vol)
        loss, _ = selfsup.photometric_loss(img, right_wide, margin, agg, 60.0)
        loss.backward()
        opt.step()
        losses.append(float(loss))
    assert losses[-1] < losses[0], losses
    assert all(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in model.parameters())
