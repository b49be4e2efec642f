# SPDX-License-Identifier: Apache-2.0
"""The synthetic scenes (opencv_dt_train/synthetic.py): the renderer moves a plane by its
disparity between the views, the GT of the two views agrees where both see a point, scenes are
reproducible from their seed, and the trainer takes steps on them."""
import random

import numpy as np
import pytest

from opencv_dt_train import synthetic as syn
from test_training import tsukuba_crop


def bank(seed=0, count=8):
    rng = np.random.default_rng(seed)
    images = [rng.integers(0, 256, size=(80, 90, 3), dtype=np.uint8) for _ in range(2)]
    return syn.texture_bank(images, random.Random(seed), count=count, size=64)


def test_texture_bank_cuts_patches_of_its_images():
    b = bank()
    assert len(b) == 8 and all(t.shape == (64, 64, 3) for t in b)
    with pytest.raises(ValueError, match="at least 32 px"):
        syn.texture_bank([np.zeros((20, 200, 3), np.uint8)], random.Random(0), size=64)


def test_a_fronto_parallel_plane_moves_by_its_disparity():
    textures = bank()
    layer = syn.Layer(d0=7.0, gx=0.0, gy=0.0, texture=0, tex_scale=1.3, tex_offset=(3.0, 5.0),
                      shape="all", shape_params=())
    left, dl = syn._render([layer], textures, 40, 12, "left")
    right, dr = syn._render([layer], textures, 40, 12, "right")
    assert np.all(dl == 7.0) and np.all(dr == 7.0)
    # the point at left column x is at right column x - 7
    np.testing.assert_allclose(right[:, :33], left[:, 7:], atol=1e-3)
    assert np.abs(right[:, :33] - left[:, :33]).max() > 10  # and not where it was


def test_a_slanted_plane_keeps_its_points_between_the_views():
    textures = bank()
    layer = syn.Layer(d0=10.0, gx=0.1, gy=-0.05, texture=1, tex_scale=2.0, tex_offset=(0, 0),
                      shape="all", shape_params=())
    _, dl = syn._render([layer], textures, 60, 20, "left")
    _, dr = syn._render([layer], textures, 60, 20, "right")
    y, x = np.mgrid[0:20, 0:60]
    np.testing.assert_allclose(dl, 10.0 + 0.1 * (x - 30) - 0.05 * (y - 10), atol=1e-3)
    # right pixel xr sees the left point xr + d_right(xr), whose left disparity is the same
    xl = x + dr
    inside = xl <= 59
    expected = 10.0 + 0.1 * (xl - 30) - 0.05 * (y - 10)
    np.testing.assert_allclose(dr[inside], expected[inside], atol=1e-3)


def test_the_nearer_layer_occludes_and_decals_win_ties():
    textures = bank()
    far = syn.Layer(5.0, 0.0, 0.0, 0, 1.0, (0, 0), "all", ())
    near = syn.Layer(15.0, 0.0, 0.0, 1, 1.0, (0, 0), "rect", (20.0, 10.0, 5.0, 20.0, 0.0))
    decal = syn.Layer(5.0, 0.0, 0.0, 2, 1.0, (0, 0), "rect", (40.0, 10.0, 3.0, 20.0, 0.0))
    _, dl = syn._render([far, near, decal], textures, 60, 20, "left")
    _, dr = syn._render([far, near, decal], textures, 60, 20, "right")
    assert np.all(np.abs(dl[:, 15:26] - 15.0) < 1e-3)   # the near rectangle, x in [15, 25]
    assert np.all(np.abs(dl[:, 30:36] - 5.0) < 1e-2)    # far plane between them
    assert np.all(np.abs(dr[:, 0:11] - 15.0) < 1e-3)    # the rectangle at x - 15 in the right
    left, _ = syn._render([far, decal], textures, 60, 20, "left")
    plain, _ = syn._render([far], textures, 60, 20, "left")
    assert np.abs(left[:, 38:43] - plain[:, 38:43]).max() > 10  # the decal is painted on it


def test_make_scene_gives_consistent_exact_gt_and_is_reproducible():
    textures = bank(count=16)
    views = syn.make_scene(random.Random(4), textures, 96, 64, 32)
    again = syn.make_scene(random.Random(4), textures, 96, 64, 32)
    assert [v.name for v in views] == ["synthetic", "synthetic#mirrored"]
    left, mirrored = views
    np.testing.assert_array_equal(left.left, again[0].left)
    assert left.left.shape == (64, 96, 3) and left.left.dtype == np.uint8
    assert left.gt.shape == (64, 96) and 0 < left.gt.min() and left.gt.max() < 32
    # the right view's GT (un-mirrored) agrees with the left's at x - d for most pixels: all but
    # the occluded ones
    gt_right = mirrored.gt[:, ::-1]
    y, x = np.mgrid[0:64, 0:96]
    xr = np.rint(x - left.gt).astype(int)
    ok = xr >= 0
    agree = np.abs(gt_right[y[ok], xr[ok]] - left.gt[ok]) < 0.75
    assert agree.mean() > 0.7


def test_training_on_synthetic_scenes_moves_the_model(tmp_path):
    import train
    img, _, _ = tsukuba_crop()
    args = train.parse_args(["--data", "x", "--out", str(tmp_path), "--synthetic-batch", "1",
                             "--gt-weight", "0", "--loss", "soft_error", "--crop", "48x32",
                             "--synthetic-ndisp", "16", "--lr", "1e-2"])
    tr = train.Trainer(args)
    tr.texture_bank = syn.texture_bank([img], random.Random(0), count=8, size=32)
    before = [p.detach().clone() for p in tr.model.parameters()]
    rng = random.Random(0)
    losses = []
    for _ in range(3):
        tr.opt.zero_grad()
        total = 0.0
        for crop in tr.synthetic_views(rng):
            l, n = tr.gt_loss(*crop)
            assert n > 0
            l.backward()
            total += float(l)
        tr.opt.step()
        losses.append(total)
    moved = sum(float((p.detach() - b).abs().sum()) for p, b in zip(tr.model.parameters(), before))
    assert moved > 0 and all(np.isfinite(losses))
    with pytest.raises(SystemExit):
        train.parse_args(["--out", "x", "--synthetic-batch", "-1"])


def test_the_exponent_mean_penalty_pulls_the_mean_exponent_to_one(tmp_path):
    import torch
    import train
    img, _, _ = tsukuba_crop()
    base = ["--data", "x", "--out", str(tmp_path), "--synthetic-batch", "1", "--gt-weight", "0",
            "--loss", "soft_error", "--crop", "48x32", "--synthetic-ndisp", "16"]
    plain = train.Trainer(train.parse_args(base))
    tied = train.Trainer(train.parse_args(base + ["--exponent-mean-weight", "10"]))
    tied.model.load_state_dict(plain.model.state_dict())
    with torch.no_grad():  # every exponent 2 sigmoid(1) = 1.46: the mean 0.46 above 1
        for m in (plain.model, tied.model):
            m.fuse.weight.zero_()
            m.fuse.bias.fill_(1.0)
    bank_ = syn.texture_bank([img], random.Random(0), count=8, size=32)
    plain.texture_bank = tied.texture_bank = bank_
    crop = plain.synthetic_views(random.Random(1))[0]
    l0, _ = plain.gt_loss(*crop)
    l1, _ = tied.gt_loss(*crop)
    s = 2.0 * torch.sigmoid(torch.tensor(1.0))
    assert abs(float(l1 - l0) - 10 * 2 * float(s - 1) ** 2) < 1e-4
    l1.backward()
    assert float(tied.model.fuse.bias.grad.sum()) > 0  # descent lowers the exponents
    with pytest.raises(SystemExit):
        train.parse_args(["--out", "x", "--exponent-mean-weight", "-1"])
