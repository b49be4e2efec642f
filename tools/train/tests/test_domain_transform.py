# SPDX-License-Identifier: Apache-2.0
"""The DT autograd function: forward equal to the library's loops, backward verified by
gradcheck (float64, small random volumes of odd sizes, one and two iterations)."""
import pytest
import torch

from opencv_dt_train.domain_transform import domain_transform


def naive(vol, wh, wv):
    """Transcription of src/stages/domain_transform.cpp (LR, RL, TB, BT; RL/BT use W(x+1))."""
    v = vol.clone()
    _, _, H, W = v.shape
    for x in range(1, W):
        v[..., x] = v[..., x] + wh[:, None, :, x] * (v[..., x - 1] - v[..., x])
    for x in range(W - 2, -1, -1):
        v[..., x] = v[..., x] + wh[:, None, :, x + 1] * (v[..., x + 1] - v[..., x])
    for y in range(1, H):
        v[..., y, :] = v[..., y, :] + wv[:, None, y, :] * (v[..., y - 1, :] - v[..., y, :])
    for y in range(H - 2, -1, -1):
        v[..., y, :] = v[..., y, :] + wv[:, None, y + 1, :] * (v[..., y + 1, :] - v[..., y, :])
    return v


@pytest.mark.parametrize("shape", [(1, 1, 1, 1), (1, 4, 9, 11), (2, 3, 13, 1), (1, 2, 1, 17)])
def test_forward_is_the_library_recursion_bitwise(shape):
    g = torch.Generator().manual_seed(sum(shape))
    B, D, H, W = shape
    v, wh, wv = torch.rand(shape, generator=g), torch.rand(B, H, W, generator=g), torch.rand(B, H, W, generator=g)
    assert torch.equal(domain_transform(v, wh, wv), naive(v, wh, wv))


def test_constant_volume_is_unchanged_and_zero_weights_are_identity():
    v = torch.rand(1, 3, 7, 9)
    assert torch.equal(domain_transform(v, torch.zeros(1, 7, 9), torch.zeros(1, 7, 9)), v)
    c = torch.full((1, 2, 5, 6), 0.25)
    assert torch.allclose(domain_transform(c, torch.rand(1, 5, 6), torch.rand(1, 5, 6)), c)


@pytest.mark.parametrize("iterations", [1, 2])
def test_gradcheck_float64(iterations):
    g = torch.Generator().manual_seed(iterations)
    v = torch.rand(2, 3, 5, 7, dtype=torch.float64, generator=g).requires_grad_()
    wh = torch.rand(2, 5, 7, dtype=torch.float64, generator=g).requires_grad_()
    wv = torch.rand(2, 5, 7, dtype=torch.float64, generator=g).requires_grad_()
    assert torch.autograd.gradcheck(lambda a, b, c: domain_transform(a, b, c, iterations),
                                    (v, wh, wv), eps=1e-6, atol=1e-8)


def test_backward_matches_autograd_through_the_naive_loops():
    g = torch.Generator().manual_seed(5)
    v = torch.rand(1, 4, 6, 8, dtype=torch.float64, generator=g)
    wh = torch.rand(1, 6, 8, dtype=torch.float64, generator=g)
    wv = torch.rand(1, 6, 8, dtype=torch.float64, generator=g)
    up = torch.rand(1, 4, 6, 8, dtype=torch.float64, generator=g)
    grads = []
    for f in (domain_transform, naive):
        a, b, c = (t.clone().requires_grad_() for t in (v, wh, wv))
        (f(a, b, c) * up).sum().backward()
        grads.append((a.grad, b.grad, c.grad))
    for x, y in zip(*grads):
        assert torch.allclose(x, y, rtol=1e-12, atol=1e-12)
