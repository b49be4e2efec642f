# SPDX-License-Identifier: Apache-2.0
"""Synthetic stereo scenes made on the fly (issue #14): layered, textured, slanted planes with
occlusions and exact ground truth for both views, in unlimited variety.

Each layer is a plane d(x, y) = d0 + gx (x - cx) + gy (y - cy) in the left image's coordinates,
cut out by a shape (ellipse, rotated rectangle or convex polygon) and painted with a texture
taken from real images. A point of the layer at left column x appears in the right image at
x - d(x, y), so the right image samples the layer at the x that solves x - d(x, y) = xr; both
views keep, per pixel, the layer with the largest disparity (a z-buffer, so slanted layers may
cross). Scenes are rendered at twice the size and box-downscaled (anti-aliased edges); the GT is
the disparity at each output pixel's top-left sample, halved, as data.downscale_disparity does.

What the edge weights must learn to tell apart is built in on purpose: a tenth of the layers are
decals (coplanar with the layer below, a colour edge without a depth edge), a tenth reuse the
texture of the layer below at another depth (a depth edge without a colour edge), and a tenth of
the textures are flattened to low contrast (textureless surfaces, where smoothing far is right)."""

import math
import random
from dataclasses import dataclass
from typing import List

import numpy as np

from . import data as ds

SUPERSAMPLE = 2


@dataclass
class Layer:
    d0: float
    gx: float
    gy: float
    texture: int
    tex_scale: float
    tex_offset: tuple
    shape: str
    shape_params: tuple
    contrast: float = 1.0


def texture_bank(images: List[np.ndarray], rng: random.Random, count=256, size=128):
    """`count` square colour patches (size x size, uint8 BGR) cut from `images` (BGR or gray) at
    random places and scales (each patch covers 0.5-2x its size in its image)."""
    bank = []
    usable = [im for im in images if min(im.shape[:2]) >= size // 2]
    if not usable:
        raise ValueError(f"texture_bank: no image at least {size // 2} px on each side")
    for _ in range(count):
        im = rng.choice(usable)
        if im.ndim == 2:
            im = np.repeat(im[:, :, None], 3, axis=2)
        h, w = im.shape[:2]
        side = min(h, w, int(size * rng.uniform(0.5, 2.0)))
        y0, x0 = rng.randrange(0, h - side + 1), rng.randrange(0, w - side + 1)
        patch = im[y0:y0 + side, x0:x0 + side].astype(np.float32)
        idx = (np.arange(size) * side / size).astype(int)
        bank.append(patch[idx][:, idx])
    return bank


def _plane(rng, w, h, ndisp, near=None):
    """A plane's (d0, gx, gy) whose disparity stays in [1, 0.9 ndisp] over the image; `near`:
    at least that much in front of a disparity."""
    lo = 1.0 if near is None else min(near + 2.0, 0.8 * ndisp)
    d0 = rng.uniform(lo, 0.85 * ndisp)
    slant = rng.random()
    gx = rng.uniform(-0.15, 0.15) if slant < 0.6 else 0.0
    gy = rng.uniform(-0.25, 0.25) if slant < 0.4 or slant > 0.8 else 0.0
    corners = [d0 + gx * sx * w / 2 + gy * sy * h / 2 for sx in (-1, 1) for sy in (-1, 1)]
    lo_c, hi_c = min(corners), max(corners)
    if lo_c < 1.0 or hi_c > 0.9 * ndisp:  # too steep for the range: flatten it
        gx = gy = 0.0
    return d0, gx, gy


def _shape(rng, w, h):
    kind = rng.choice(["ellipse", "rect", "polygon"])
    cx, cy = rng.uniform(-0.1, 1.1) * w, rng.uniform(-0.1, 1.1) * h
    rx, ry = rng.uniform(0.04, 0.35) * w, rng.uniform(0.04, 0.35) * h
    if kind == "polygon":
        n = rng.randrange(3, 8)
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
        pts = tuple((cx + rx * math.cos(a) * rng.uniform(0.6, 1.0),
                     cy + ry * math.sin(a) * rng.uniform(0.6, 1.0)) for a in angles)
        return kind, pts
    return kind, (cx, cy, rx, ry, rng.uniform(0, math.pi))


def _inside(shape, params, x, y):
    """Boolean mask of the points (x, y) (arrays of one shape) inside the layer's shape."""
    if shape == "all":
        return np.ones(x.shape, bool)
    if shape == "polygon":
        inside = np.ones(x.shape, bool)
        n = len(params)
        # convex, counter-clockwise by angle: inside = left of every edge
        for i in range(n):
            (x1, y1), (x2, y2) = params[i], params[(i + 1) % n]
            inside &= (x2 - x1) * (y - y1) - (y2 - y1) * (x - x1) >= 0
        return inside
    cx, cy, rx, ry, a = params
    u = (x - cx) * math.cos(a) + (y - cy) * math.sin(a)
    v = -(x - cx) * math.sin(a) + (y - cy) * math.cos(a)
    if shape == "ellipse":
        return (u / rx) ** 2 + (v / ry) ** 2 <= 1.0
    return (np.abs(u) <= rx) & (np.abs(v) <= ry)


def _sample_texture(tex, u, v):
    """Bilinear sample of a (S, S, 3) texture at (u, v), mirrored beyond its edges."""
    s = tex.shape[0]
    period = 2 * (s - 1)

    def mirror(t):
        t = np.mod(t, period)
        return np.where(t > s - 1, period - t, t)

    u, v = mirror(u), mirror(v)
    u0 = np.minimum(np.floor(u).astype(int), s - 2)
    v0 = np.minimum(np.floor(v).astype(int), s - 2)
    fu, fv = (u - u0)[..., None], (v - v0)[..., None]
    return ((tex[v0, u0] * (1 - fu) + tex[v0, u0 + 1] * fu) * (1 - fv) +
            (tex[v0 + 1, u0] * (1 - fu) + tex[v0 + 1, u0 + 1] * fu) * fv)


def _render(layers, bank, w, h, view):
    """One view at (h, w): colour (h, w, 3) float32 and disparity (h, w) float32."""
    y, xv = np.mgrid[0:h, 0:w].astype(np.float64)
    colour = np.zeros((h, w, 3), np.float32)
    zbuf = np.full((h, w), -np.inf)
    cx, cy = w / 2.0, h / 2.0
    for i, L in enumerate(layers):
        if view == "left":
            x = xv
        else:  # the left column whose match is xv: x - d(x, y) = xv
            x = (xv + L.d0 - L.gx * cx + L.gy * (y - cy)) / (1.0 - L.gx)
        d = L.d0 + L.gx * (x - cx) + L.gy * (y - cy) + 1e-4 * i  # decals win their ties
        mask = _inside(L.shape, L.shape_params, x, y) & (d > zbuf)
        if not mask.any():
            continue
        u = (x[mask] - L.tex_offset[0]) / L.tex_scale
        v = (y[mask] - L.tex_offset[1]) / L.tex_scale
        c = _sample_texture(bank[L.texture], u, v)
        if L.contrast != 1.0:
            c = c.mean(axis=0) + (c - c.mean(axis=0)) * L.contrast
        colour[mask] = c
        zbuf[mask] = d[mask]
    return colour, zbuf.astype(np.float32)


def random_layers(rng, bank, w, h, ndisp):
    """A background plane covering everything and 2-12 layers in front of or on it (in image
    coordinates of the supersampled size)."""
    def texture():
        return (rng.randrange(len(bank)), rng.uniform(0.5, 1.5) * SUPERSAMPLE,
                (rng.uniform(0, 200), rng.uniform(0, 200)),
                rng.uniform(0.05, 0.3) if rng.random() < 0.1 else 1.0)

    d0, gx, gy = _plane(rng, w, h, ndisp * SUPERSAMPLE * 0.5)
    t, s, o, c = texture()
    layers = [Layer(d0, gx, gy, t, s, o, "all", (), c)]
    for _ in range(rng.randrange(2, 13)):
        below = rng.choice(layers)
        kind = rng.random()
        shape, params = _shape(rng, w, h)
        t, s, o, c = texture()
        if kind < 0.1:  # a decal: coplanar with a layer below, a colour edge only
            layers.append(Layer(below.d0, below.gx, below.gy, t, s, o, shape, params, c))
            continue
        d0, gx, gy = _plane(rng, w, h, ndisp * SUPERSAMPLE, near=below.d0)
        if kind < 0.2:  # the texture of the layer below: a depth edge only
            t, s, o, c = below.texture, below.tex_scale, below.tex_offset, below.contrast
        layers.append(Layer(d0, gx, gy, t, s, o, shape, params, c))
    return layers


def make_scene(rng: random.Random, bank, width, height, ndisp, channels=3, name="synthetic"):
    """One synthetic scene: views (left reference, and the mirrored right one) with exact GT,
    as data.View objects (uint8 BGR or gray images, GT in pixels, ndisp)."""
    W, H = width * SUPERSAMPLE, height * SUPERSAMPLE
    layers = random_layers(rng, bank, W, H, ndisp)
    gain = rng.uniform(0.92, 1.08)
    bias = rng.uniform(-6, 6)
    noise = rng.uniform(0.5, 3.0)
    nrng = np.random.default_rng(rng.randrange(1 << 30))
    views = {}
    for view in ("left", "right"):
        colour, disp = _render(layers, bank, W, H, view)
        if view == "right":
            colour = colour * gain + bias
        img = ds.downscale(np.clip(np.rint(colour), 0, 255).astype(np.uint8), SUPERSAMPLE)
        img = np.clip(img + nrng.normal(0, noise, img.shape), 0, 255).astype(np.uint8)
        if channels == 1:
            img = img.mean(axis=2).astype(np.uint8)
        views[view] = (img, ds.downscale_disparity(disp, SUPERSAMPLE))
    (left, gt), (right, gt_right) = views["left"], views["right"]
    return [ds.View(name, left, right, gt, ndisp),
            ds.View(name + "#mirrored", np.ascontiguousarray(right[:, ::-1]),
                    np.ascontiguousarray(left[:, ::-1]), np.ascontiguousarray(gt_right[:, ::-1]),
                    ndisp)]
