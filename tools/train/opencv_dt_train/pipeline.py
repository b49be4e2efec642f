# SPDX-License-Identifier: Apache-2.0
"""The library's left-view pipeline (stages 1-4 of src/pipeline.hpp) in PyTorch, the training
loss, and the metrics the trainer reports."""

import numpy as np
import torch

from . import cost_volume as cv
from .domain_transform import domain_transform


def aggregate(model, image, volume, iterations=1):
    """image (H, W[, C]) uint8 tensor, volume (D, H, W) -> aggregated (D, H, W) and the
    full-resolution weights (W_hor, W_vert), each (H, W)."""
    wh, wv = model(image.unsqueeze(0))
    agg = domain_transform(volume.unsqueeze(0), wh, wv, iterations)[0]
    return agg, wh[0], wv[0]


def aggregate_with(weights, volume, iterations=1):
    """Aggregation with given weights (e.g. the classical ones): (W_hor, W_vert) (H, W)."""
    wh, wv = weights
    return domain_transform(volume.unsqueeze(0), wh.unsqueeze(0), wv.unsqueeze(0), iterations)[0]


def wta(agg, min_disparity=0):
    """Integer winner-takes-all (ties: smallest d) over the cells the library allows; -1 below
    minDisparity marks "no disparity" as in the library."""
    D, _, W = agg.shape
    valid = cv.valid_mask(D, W, min_disparity, agg.device)
    masked = torch.where(valid, agg, torch.full_like(agg, float("inf")))
    d = masked.argmin(dim=0).to(torch.float32) + min_disparity
    d[~valid.any(dim=0).expand_as(d)] = min_disparity - 1
    return d


def loss(agg, gt, temperature, min_disparity=0):
    """Cross-entropy of softmax(-temperature * cost) over the allowed disparities against the GT
    disparity rounded to a bin (one-hot); pixels without GT or outside the range are masked.
    Returns (mean loss, number of pixels)."""
    D, H, W = agg.shape
    valid = cv.valid_mask(D, W, min_disparity, agg.device)
    logits = torch.where(valid, -temperature * agg, torch.full_like(agg, -float("inf")))
    k = torch.round(gt) - min_disparity
    x = torch.arange(W, device=agg.device).view(1, -1).expand(H, W)
    ok = (gt > 0) & torch.isfinite(gt) & (k >= 0) & (k < D) & (x - (k + min_disparity) >= 0)
    if not bool(ok.any()):
        return agg.sum() * 0.0, 0
    logp = torch.log_softmax(logits, dim=0)
    kk = k.clamp(0, D - 1).long().unsqueeze(0)
    nll = -logp.gather(0, kk)[0]
    return nll[ok].mean(), int(ok.sum())


def soft_error_loss(agg, gt, tau, tolerance=1.0, min_disparity=0):
    """A smooth count of winner-takes-all errors: mean over GT pixels of
    sigmoid((min cost within `tolerance` of the GT - min cost elsewhere) / tau). Unlike the
    cross-entropy it saturates, so pixels that are already badly wrong (textureless areas) cannot
    outweigh the pixels that flip at depth edges when the weights smooth more. Returns (mean loss,
    number of pixels)."""
    D, H, W = agg.shape
    valid = cv.valid_mask(D, W, min_disparity, agg.device)
    d = (torch.arange(D, dtype=agg.dtype, device=agg.device) + min_disparity).view(-1, 1, 1)
    near = (d - gt.unsqueeze(0)).abs() <= tolerance
    inf = torch.full_like(agg, float("inf"))
    c_near = torch.where(near & valid, agg, inf).amin(dim=0)
    c_far = torch.where(~near & valid, agg, inf).amin(dim=0)
    ok = (gt > 0) & torch.isfinite(gt) & torch.isfinite(c_near) & torch.isfinite(c_far)
    if not bool(ok.any()):
        return agg.sum() * 0.0, 0
    return torch.sigmoid((c_near[ok] - c_far[ok]) / tau).mean(), int(ok.sum())


def errors(disp, gt, kitti=False):
    """Percentage of GT pixels (gt > 0, finite) in error: > 2 px (Middlebury bad-2) or, when
    `kitti`, > 3 px and > 5 % (D1). Invalid predictions count as errors."""
    ok = (gt > 0) & torch.isfinite(gt)
    err = (disp - gt).abs()
    bad = (err > 3.0) & (err > 0.05 * gt) if kitti else err > 2.0
    bad |= disp < 0
    return 100.0 * float(bad[ok].sum()) / max(1, int(ok.sum()))


def volume_for(view, alpha, window):
    return cv.cost_volume(view.left, view.right, view.ndisp, 0, alpha, window)


def to_tensor(img: np.ndarray):
    return torch.from_numpy(np.ascontiguousarray(img))
