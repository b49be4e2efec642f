# SPDX-License-Identifier: Apache-2.0
"""Stage 1 of the library (src/stages/cost_volume.cpp), term for term: BT.601 fixed-point
grayscale, census over a clamped window, and the matching cost

    alpha * SAD / (255 * channels) + (1 - alpha) * hamming / (window^2 - 1)

(computed as SAD * w_sad + hamming * w_ham, the two weights rounded to float32 first)
with the library's out-of-image rule (the cell of x whose match x - d leaves the right image takes
the cost of the nearest column whose match is inside). Every float operation is done in float32
in the library's order, so the volumes are bitwise equal to the C++ reference.

Layout here: (D, H, W) float32, slice k is disparity minDisparity + k (the library stores the
same cells as (H, W*D) with d innermost)."""

import numpy as np
import torch

_POPCOUNT8 = torch.tensor([bin(i).count("1") for i in range(256)], dtype=torch.uint8)


def grayscale(img: np.ndarray) -> np.ndarray:
    """uint8 BGR HxWx3 -> HxW with OpenCV's fixed-point weights; gray is returned as is."""
    if img.ndim == 2:
        return img
    p = img.astype(np.uint32)
    return ((p[:, :, 0] * 1868 + p[:, :, 1] * 9617 + p[:, :, 2] * 4899 + (1 << 13)) >> 14).astype(
        np.uint8)


def census_bytes(gray: np.ndarray, window: int) -> torch.Tensor:
    """Census descriptors packed as bytes, (nbytes, H, W) uint8. The bit order differs from the
    library's 64-bit word, which does not change any Hamming distance."""
    r = window // 2
    h, w = gray.shape
    g = torch.from_numpy(gray.astype(np.int16))
    ys = torch.arange(h)
    xs = torch.arange(w)
    bits = []
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx == 0 and dy == 0:
                continue
            yy = (ys + dy).clamp(0, h - 1)
            xx = (xs + dx).clamp(0, w - 1)
            bits.append((g[yy][:, xx] < g).to(torch.uint8))
    n = len(bits)
    nbytes = (n + 7) // 8
    packed = torch.zeros((nbytes, h, w), dtype=torch.uint8)
    for i, b in enumerate(bits):
        packed[i // 8] |= b << (i % 8)
    return packed


def cost_volume(left: np.ndarray, right: np.ndarray, ndisp: int, min_disparity: int = 0,
                alpha: float = 0.43, window: int = 7) -> torch.Tensor:
    """(D, H, W) float32 cost volume of `left` against `right` (uint8 BGR or gray)."""
    assert left.shape == right.shape and left.dtype == np.uint8
    h, w = left.shape[:2]
    cn = 1 if left.ndim == 2 else left.shape[2]
    cl = census_bytes(grayscale(left), window)
    cr = census_bytes(grayscale(right), window)
    L = torch.from_numpy(left.reshape(h, w, cn).astype(np.int32))
    R = torch.from_numpy(right.reshape(h, w, cn).astype(np.int32))
    alpha32 = np.float32(alpha)
    beta = np.float32(1.0) - alpha32
    sad_scale = np.float32(1.0) / (np.float32(255.0) * np.float32(cn))
    ham_scale = np.float32(1.0) / np.float32(window * window - 1)
    # the library's MATCH_COST: the weights rounded to float32, then one multiply each
    sad_weight = alpha32 * sad_scale
    ham_weight = beta * ham_scale
    vol = torch.empty((ndisp, h, w), dtype=torch.float32)
    x = torch.arange(w)
    for k in range(ndisp):
        d = min_disparity + k
        # slices with no match at all (|d| >= w) read clamped pixels, as the library does
        xl = x.clamp(min=max(d, 0)).clamp(max=min(w - 1, w - 1 + d)).clamp(0, w - 1)
        xr = (xl - d).clamp(0, w - 1)
        sad = (L[:, xl, :] - R[:, xr, :]).abs().sum(dim=2)
        ham = _POPCOUNT8[(cl[:, :, xl] ^ cr[:, :, xr]).long()].to(torch.int32).sum(dim=0)
        vol[k] = sad.to(torch.float32) * float(sad_weight) + ham.to(torch.float32) * float(ham_weight)
    return vol


def valid_mask(ndisp: int, width: int, min_disparity: int = 0, device=None) -> torch.Tensor:
    """(D, 1, W) bool: the cells the winner-takes-all may choose (0 <= x - d <= w - 1)."""
    d = torch.arange(ndisp, device=device).view(-1, 1, 1) + min_disparity
    x = torch.arange(width, device=device).view(1, 1, -1)
    return (x - d >= 0) & (x - d <= width - 1)
