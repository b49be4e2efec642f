# SPDX-License-Identifier: Apache-2.0
"""A few training steps on a tiny bundled crop lower the loss; the loss masks what it must."""
import os

import torch

from conftest import DATA
from opencv_dt_train import cost_volume as cv
from opencv_dt_train import data as ds
from opencv_dt_train import pipeline as pl
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn


def tsukuba_crop(x=150, y=100, w=64, h=48):
    s = ds.select(ds.load_index(DATA), "middlebury2001/tsukuba")[0]
    left = ds.read_image(s.left, 3)[y:y + h, x:x + w].copy()
    right = ds.read_image(s.right, 3)[y:y + h, x:x + w].copy()
    gt = ds.read_disparity(s.gt, s.gt_format, s.gt_scale)[y:y + h, x:x + w].copy()
    return left, right, gt


def test_training_steps_lower_the_loss():
    torch.manual_seed(0)
    left, right, gt = tsukuba_crop()
    vol = cv.cost_volume(left, right, 16)
    model = EdgeCnn(CnnConfig(layers=[1, 1], widths=[4, 8]))
    opt = torch.optim.Adam(model.parameters(), lr=1e-2)
    img, g = pl.to_tensor(left), pl.to_tensor(gt)
    losses = []
    for _ in range(20):
        opt.zero_grad()
        agg, _, _ = pl.aggregate(model, img, vol)
        loss, n = pl.loss(agg, g, 60.0)
        loss.backward()
        opt.step()
        losses.append(float(loss))
    assert n > 0.9 * gt.size  # tsukuba has GT nearly everywhere
    assert losses[-1] < 0.9 * losses[0], losses
    # The CNN's parameters all received gradient through the domain transform.
    assert all(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in model.parameters())


def test_loss_masks_pixels_without_gt_and_out_of_range():
    agg = torch.rand(4, 3, 5)
    gt = torch.zeros(3, 5)
    assert pl.loss(agg, gt, 10.0)[1] == 0               # no GT anywhere
    gt[1, 3] = 2.0                                       # x - d = 1 >= 0: counted
    gt[0, 1] = 2.0                                       # x - d < 0: no such match, masked
    gt[2, 4] = 9.0                                       # beyond the range: masked
    loss, n = pl.loss(agg, gt, 10.0)
    assert n == 1
    expected = -torch.log_softmax(-10.0 * agg[:, 1, 3], dim=0)[2]
    assert torch.allclose(loss, expected)


def test_wta_respects_the_librarys_valid_cells():
    agg = torch.ones(5, 2, 4)
    agg[4] = 0.0                  # cheapest everywhere, but only valid where x >= 4: nowhere
    agg[1, :, 3] = 0.5
    d = pl.wta(agg)
    assert d[:, 3].tolist() == [1.0, 1.0]
    assert d[:, 0].tolist() == [0.0, 0.0]  # only d = 0 is valid at x = 0


def test_soft_error_loss_counts_winner_takes_all_errors():
    # Two pixels: one whose cheapest cost is at the GT (margin -0.5), one wrong (margin +0.5).
    agg = torch.ones(6, 1, 8)
    agg[2, 0, 5] = 0.5          # pixel x=5, GT 2: right
    agg[4, 0, 6] = 0.5          # pixel x=6, GT 1: the winner d=4 is 3 away: wrong
    agg[1, 0, 6] = 1.0
    gt = torch.zeros(1, 8)
    gt[0, 5], gt[0, 6] = 2.0, 1.0
    loss, n = pl.soft_error_loss(agg, gt, tau=0.01)
    assert n == 2
    assert abs(float(loss) - 0.5) < 1e-6       # ~0 for the right pixel, ~1 for the wrong one
    # A neighbour within the tolerance of the GT is not an error.
    agg2 = torch.ones(6, 1, 8)
    agg2[3, 0, 5] = 0.5
    assert float(pl.soft_error_loss(agg2, gt * (gt == 2), tau=0.01)[0]) < 1e-6
