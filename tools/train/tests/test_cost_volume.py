# SPDX-License-Identifier: Apache-2.0
"""The trainer's cost volume against a per-cell transcription of src/stages/cost_volume.cpp
(gray and colour, odd sizes, negative minDisparity, census 3/5/7)."""
import numpy as np
import pytest

from opencv_dt_train import cost_volume as cv


def naive_cell(left, right, x, y, d, alpha, window):
    h, w = left.shape[:2]
    gl, gr = cv.grayscale(left).astype(int), cv.grayscale(right).astype(int)
    r = window // 2

    def census(g, cx):
        bits = []
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                if dx or dy:
                    bits.append(g[min(max(y + dy, 0), h - 1), min(max(cx + dx, 0), w - 1)] < g[y, cx])
        return np.array(bits)

    xl = min(max(min(max(x, max(d, 0)), min(w - 1, w - 1 + d)), 0), w - 1)
    xr = min(max(xl - d, 0), w - 1)
    cn = 1 if left.ndim == 2 else left.shape[2]
    sad = int(np.abs(left[y, xl].astype(int) - right[y, xr].astype(int)).sum())
    ham = int((census(gl, xl) != census(gr, xr)).sum())
    a = np.float32(alpha)
    # MATCH_COST of cl/matching_cost.h, in its float32 order: weights first, then one multiply each
    w_sad = a * (np.float32(1) / (np.float32(255) * np.float32(cn)))
    w_ham = (np.float32(1) - a) * (np.float32(1) / np.float32(window * window - 1))
    return np.float32(sad) * w_sad + np.float32(ham) * w_ham


@pytest.mark.parametrize("channels,size,ndisp,mind,window", [
    (3, (13, 17), 7, 0, 7), (1, (9, 21), 5, -3, 5), (3, (5, 11), 9, 2, 3)])  # d in (-w, w), as the matcher requires
def test_matches_per_cell_definition(channels, size, ndisp, mind, window):
    rng = np.random.default_rng(channels + ndisp)
    shape = size if channels == 1 else (*size, channels)
    left = rng.integers(0, 256, shape, dtype=np.uint8)
    right = rng.integers(0, 256, shape, dtype=np.uint8)
    vol = cv.cost_volume(left, right, ndisp, mind, 0.43, window).numpy()
    h, w = size
    for k in range(ndisp):
        for y in range(h):
            for x in range(w):
                assert vol[k, y, x] == naive_cell(left, right, x, y, mind + k, 0.43, window), (k, y, x)


def test_grayscale_is_opencv_fixed_point():
    img = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 20, 30]]], np.uint8)  # BGR
    # (b*1868 + g*9617 + r*4899 + 8192) >> 14
    assert cv.grayscale(img).tolist() == [[29, 150, 76, 22]]
