# SPDX-License-Identifier: Apache-2.0
"""Stage 3 of the library (src/stages/domain_transform.cpp, cl/domain_transform.cl) as autograd
functions with the paper's backward recursion.

One pass along an axis, with the link weight a_n between positions n-1 and n:

    y_0 = I_0,   y_n = I_n + a_n * (y_{n-1} - I_n)          (n >= 1; = (1 - a_n) I_n + a_n y_{n-1})

computed as written (the library's operation order, float32 rounds alike). Backward, with
g_n = dL/dy_n from downstream, the adjoint runs the other way:

    s_{N-1} = g_{N-1},   s_{n-1} = g_{n-1} + a_n * s_n
    dL/dI_n = (1 - a_n) s_n (n >= 1), dL/dI_0 = s_0,   dL/da_n = s_n * (y_{n-1} - I_n)

dL/da is summed over the disparities, which share one weight map. The loops run over the scanned
axis only; each step is one vectorised operation over every row (or column) and disparity."""

import torch


class _Recursion(torch.autograd.Function):
    """Scan along dim 0 of I (N, ...); a (N, ...) broadcasts against I (a[0] is unused)."""

    @staticmethod
    def forward(ctx, inp, a):
        y = torch.empty_like(inp)
        y[0] = inp[0]
        for n in range(1, inp.shape[0]):
            cur = inp[n]
            y[n] = cur + a[n] * (y[n - 1] - cur)
        ctx.save_for_backward(inp, a, y)
        return y

    @staticmethod
    def backward(ctx, grad):
        inp, a, y = ctx.saved_tensors
        s = grad.clone()
        for n in range(inp.shape[0] - 1, 0, -1):
            s[n - 1] += a[n] * s[n]
        g_inp = s.clone()
        g_inp[1:] = s[1:] * (1 - a[1:])
        g_a = None
        if ctx.needs_input_grad[1]:
            g_full = torch.zeros_like(s)
            g_full[1:] = s[1:] * (y[:-1] - inp[1:])
            # Sum over the dimensions along which `a` was broadcast.
            dims = [i for i in range(g_full.dim()) if a.shape[i] == 1 and g_full.shape[i] != 1]
            g_a = g_full.sum(dim=dims, keepdim=True) if dims else g_full
        return g_inp, g_a


def scan(inp, a):
    return _Recursion.apply(inp, a)


def _reverse_links(w):
    """Weights for the reversed scan: position m of the flipped axis links m-1 and m of the
    flipped order, i.e. original n+1 and n, whose weight is w[n+1] = flip(w)[m-1]."""
    wf = torch.flip(w, dims=[0])
    return torch.cat([torch.zeros_like(wf[:1]), wf[:-1]], dim=0)


def scan_both(v, w):
    """Forward then reverse pass along dim 0 (left-right then right-left, or top-bottom then
    bottom-top). v: (N, ...), w: (N, ...) broadcastable, w[n] links n-1 and n."""
    v = scan(v, w)
    vf = scan(torch.flip(v, dims=[0]), _reverse_links(w))
    return torch.flip(vf, dims=[0])


def domain_transform(volume, w_hor, w_vert, iterations=1):
    """volume (B, D, H, W), w_hor/w_vert (B, H, W): `iterations` times LR, RL, TB, BT, each
    disparity slice independently; returns the aggregated volume (B, D, H, W)."""
    # Scanned axis first, so every step reads one contiguous block.
    wh = w_hor.permute(2, 0, 1).unsqueeze(2)   # (W, B, 1, H)
    wv = w_vert.permute(1, 0, 2).unsqueeze(2)  # (H, B, 1, W)
    v = volume
    for _ in range(iterations):
        t = v.permute(3, 0, 1, 2).contiguous()      # (W, B, D, H)
        t = scan_both(t, wh)
        t = t.permute(3, 1, 2, 0).contiguous()      # (H, B, D, W)
        t = scan_both(t, wv)
        v = t.permute(1, 2, 0, 3)                   # (B, D, H, W)
    return v.contiguous()
