# SPDX-License-Identifier: Apache-2.0
"""Self-supervision for the edge weights (issue #14): rectified pairs without ground truth train
the network through a photometric loss. The aggregated costs give a soft disparity (the
expectation of softmax(-temperature * cost) over the allowed disparities); the right image,
sampled at x - that disparity, must reproduce the left image (Monodepth's 0.85 SSIM + 0.15 L1,
the worst `trim` fraction of pixels left out, which are mostly occlusions that no disparity
explains), with an edge-aware smoothness term on the soft disparity."""

import json
import math
import os
from dataclasses import dataclass
from typing import List, Optional

import numpy as np
import torch
import torch.nn.functional as F

from . import cost_volume as cv
from . import data as ds


@dataclass
class Pair:
    """A rectified pair without GT: left (reference) and right images, as OpenCV holds them, and
    the disparity range [0, ndisp)."""
    name: str
    left: np.ndarray
    right: np.ndarray
    ndisp: int
    volume: Optional[torch.Tensor] = None  # (D, H, W) cost volume, made by crop() on first use


def pair_ndisp(p95_dx, factor, lo=16, hi=128):
    """A disparity range for a pair from the 95th percentile of its feature matches' offsets
    (index.json's p95_dx_px) at 1/factor size: 1.5x that, a multiple of 8, within [lo, hi]."""
    n = int(math.ceil(1.5 * float(p95_dx) / factor / 8.0)) * 8
    return max(lo, min(hi, n))


def load_unlabeled(folder, max_width=640) -> List[Pair]:
    """The pairs of an unlabeled index.json folder (../shared/data/unlabeled), each box-downscaled
    by the smallest integer factor that makes it at most `max_width` wide, in colour."""
    with open(os.path.join(folder, "index.json")) as f:
        entries = json.load(f)
    pairs = []
    for e in entries:
        missing = [k for k in ("scene", "left", "right", "p95_dx_px") if k not in e]
        if missing:
            raise ValueError(f"{folder}/index.json: entry {e.get('scene', len(pairs))!r} lacks "
                             f"{', '.join(missing)}; expected scene, left, right and p95_dx_px")
        left = ds.read_image(os.path.join(folder, e["left"]), 3)
        right = ds.read_image(os.path.join(folder, e["right"]), 3)
        if left.shape != right.shape:
            raise ValueError(f"{e['scene']}: left {left.shape} and right {right.shape} differ")
        factor = max(1, int(math.ceil(left.shape[1] / float(max_width))))
        pairs.append(Pair("unlabeled/" + e["scene"], ds.downscale(left, factor),
                          ds.downscale(right, factor), pair_ndisp(e["p95_dx_px"], factor)))
    return pairs


def thumbnail(img, size=(48, 16)):
    """A small gray float image (box means) for comparing two pictures of any size."""
    g = img.astype(np.float32).mean(axis=2) if img.ndim == 3 else img.astype(np.float32)
    h, w = g.shape
    ys = np.linspace(0, h, size[1] + 1).astype(int)
    xs = np.linspace(0, w, size[0] + 1).astype(int)
    return np.array([[g[ys[i]:ys[i + 1], xs[j]:xs[j + 1]].mean() for j in range(size[0])]
                     for i in range(size[1])], np.float32)


def signature(img):
    """What same_picture compares of an image: its aspect ratio and its thumbnail."""
    return img.shape[1] / img.shape[0], thumbnail(img)


def same_signature(a, b, tolerance=12.0):
    """same_picture on two signature()s."""
    (ra, ta), (rb, tb) = a, b
    if abs(ra - rb) > 0.05 * max(ra, rb):
        return False
    return float(np.abs(ta - tb).mean()) < tolerance


def same_picture(a, b, tolerance=12.0):
    """Whether two images show the same picture: similar aspect ratio and a mean absolute
    difference of their thumbnails below `tolerance` gray levels."""
    return same_signature(signature(a), signature(b), tolerance)


def drop_overlaps(pairs, held_out_images):
    """The pairs whose left image is none of `held_out_images` (the validation and tuning
    scenes' left images): a picture of a held-out scene must not be trained on, GT or not.
    Returns (kept pairs, names of the dropped ones)."""
    held_out = [signature(img) for img in held_out_images]  # once, not once per pair
    kept, dropped = [], []
    for p in pairs:
        sig = signature(p.left)
        if any(same_signature(sig, h) for h in held_out):
            dropped.append(p.name)
        else:
            kept.append(p)
    return kept, dropped


def crop(pair, cw, ch, rng, alpha, census):
    """A random crop of a pair: the left image crop (ch, cw[, 3]) uint8, its cells of the whole
    pair's cost volume (D, ch, cw; computed on first use and kept in pair.volume), the right
    image's rows from up to D columns left of the crop on (so that every match x - d inside the
    picture is in it), and that margin (the number of those columns left of the crop)."""
    if pair.volume is None:
        pair.volume = cv.cost_volume(pair.left, pair.right, pair.ndisp, 0, alpha, census)
    h, w = pair.left.shape[:2]
    cw, ch = min(cw, w), min(ch, h)
    x0, y0 = rng.randrange(0, w - cw + 1), rng.randrange(0, h - ch + 1)
    margin = min(x0, pair.ndisp)
    vol = pair.volume[:, y0:y0 + ch, x0:x0 + cw].contiguous()
    right_wide = np.ascontiguousarray(pair.right[y0:y0 + ch, x0 - margin:x0 + cw])
    return np.ascontiguousarray(pair.left[y0:y0 + ch, x0:x0 + cw]), vol, right_wide, margin


def soft_disparity(agg, temperature, margin):
    """Expectation of softmax(-temperature * agg) over the disparities whose match x - d lies in
    the picture (x counted from the wider right crop's first column: x + margin)."""
    D, _, W = agg.shape
    d = torch.arange(D, dtype=agg.dtype, device=agg.device).view(-1, 1, 1)
    x = torch.arange(W, device=agg.device).view(1, 1, -1) + margin
    logits = torch.where(x - d >= 0, -temperature * agg, torch.full_like(agg, -float("inf")))
    return (torch.softmax(logits, dim=0) * d).sum(dim=0)


def to_float(img):
    """uint8 (H, W[, C]) -> float (C, H, W) in [0, 1]."""
    t = torch.as_tensor(np.ascontiguousarray(img), dtype=torch.float32) / 255.0
    return (t.unsqueeze(0) if t.dim() == 2 else t.permute(2, 0, 1)).contiguous()


def warp(right_wide, disp, margin):
    """The right image (C, H, Wr) sampled bilinearly at (x + margin - disp, y): (C, H, W)."""
    _, H, Wr = right_wide.shape
    W = disp.shape[1]
    xs = torch.arange(W, dtype=disp.dtype, device=disp.device).view(1, -1) + margin - disp
    ys = torch.arange(H, dtype=disp.dtype, device=disp.device).view(-1, 1).expand(H, W)
    grid = torch.stack([2.0 * xs / max(Wr - 1, 1) - 1.0, 2.0 * ys / max(H - 1, 1) - 1.0], dim=-1)
    return F.grid_sample(right_wide.unsqueeze(0), grid.unsqueeze(0), mode="bilinear",
                         padding_mode="border", align_corners=True)[0]


def ssim_distance(a, b):
    """(1 - SSIM) / 2 over 3x3 windows, averaged over the channels: (H, W)."""
    pool = lambda t: F.avg_pool2d(F.pad(t.unsqueeze(0), (1, 1, 1, 1), mode="replicate"), 3, 1)[0]
    mu_a, mu_b = pool(a), pool(b)
    var_a = pool(a * a) - mu_a ** 2
    var_b = pool(b * b) - mu_b ** 2
    cov = pool(a * b) - mu_a * mu_b
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    ssim = ((2 * mu_a * mu_b + c1) * (2 * cov + c2)) / ((mu_a ** 2 + mu_b ** 2 + c1) *
                                                          (var_a + var_b + c2))
    return ((1.0 - ssim) / 2.0).clamp(0.0, 1.0).mean(dim=0)


def smoothness(disp, image):
    """Edge-aware first-order smoothness of the disparity (divided by its mean, so that the term
    does not favour small disparities): |grad d| exp(-10 |grad I|), mean over the pixels."""
    d = disp / (disp.mean().detach() + 1e-3)
    g = image.mean(dim=0)
    dx = (d[:, 1:] - d[:, :-1]).abs() * torch.exp(-10.0 * (g[:, 1:] - g[:, :-1]).abs())
    dy = (d[1:] - d[:-1]).abs() * torch.exp(-10.0 * (g[1:] - g[:-1]).abs())
    return dx.mean() + dy.mean()


def photometric_loss(left, right_wide, margin, agg, temperature, trim=0.15, smooth=0.02):
    """The self-supervised loss of one crop: left (H, W[, C]) and the wider right crop uint8,
    the aggregated costs (D, H, W). Returns (loss, mean photometric error of the kept pixels)."""
    disp = soft_disparity(agg, temperature, margin)
    lt, rt = to_float(left).to(agg.device), to_float(right_wide).to(agg.device)
    warped = warp(rt, disp, margin)
    err = 0.85 * ssim_distance(lt, warped) + 0.15 * (lt - warped).abs().mean(dim=0)
    flat = err.flatten()
    keep = max(1, int(round((1.0 - trim) * flat.numel())))
    kept = torch.topk(flat, keep, largest=False).values
    photo = kept.mean()
    return photo + smooth * smoothness(disp, lt), float(photo)
