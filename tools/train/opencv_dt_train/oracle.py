# SPDX-License-Identifier: Apache-2.0
"""Oracle exponents: the prior model's per-pixel exponents s (W = W_classical^s) fit to one
training view's own ground truth, and the distillation loss that teaches them to the CNN.

Fitting a free exponent map to a view's GT shows what the weights alone can do: on the held-out
scenes it halves the library's full-pipeline error (models/README.md, "What the edge weights can do"). The
end-to-end losses on random crops do not lead the network there, even on the scenes it is
trained on; regressing the network onto these maps first (`train.py --distill-steps`) gives it a
dense target for every pixel.

The map is fit at the network's half resolution and upsampled as the network's output is
(bilinear, align_corners=False), so the CNN can represent what it is asked to regress."""

import numpy as np
import torch

from . import pipeline as pl
from .edge_cnn import exponents_from_logits, half_size, prior_weights


def fit_exponents(image, volume, gt, steps=150, lr=0.1, tau=0.01, sigma=2.0,
                  sigma_spatial=60.0, sigma_color=60.0, log=None):
    """Exponents (2, H, W) float32 in (0, sigma) for one view: free half-resolution logits,
    starting at 0 (the classical weights), optimised by Adam on the soft winner-takes-all error
    (pipeline.soft_error_loss) of the whole view against its own GT.
    image (H, W[, C]) uint8 tensor, volume (D, H, W), gt (H, W) (0 or non-finite: no GT).
    `log(step, wta_error_percent)` is called every 50 steps and at the end."""
    h, w = gt.shape
    z = torch.zeros(1, 2, *half_size(h, w), requires_grad=True)
    opt = torch.optim.Adam([z], lr=lr)
    img = image.unsqueeze(0)
    for step in range(steps + 1):
        wh, wv = prior_weights(img, exponents_from_logits(z, (h, w), sigma), sigma_spatial,
                               sigma_color)
        agg = pl.aggregate_with((wh[0], wv[0]), volume)
        if log and (step % 50 == 0 or step == steps):
            with torch.no_grad():
                log(step, pl.errors(pl.wta(agg), gt))
        if step == steps:
            break
        loss, n = pl.soft_error_loss(agg, gt, tau)
        if n == 0:
            break
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        return exponents_from_logits(z, (h, w), sigma)[0].numpy().astype(np.float32)


def distill_loss(model, image, target):
    """Mean squared difference between the prior model's full-resolution exponents for `image`
    (H, W[, C]) uint8 tensor and `target` (2, H, W), divided by sigma^2 (so in [0, 1])."""
    sigma = float(np.float32(model.cfg.sigma))
    return ((model.exponents(image.unsqueeze(0))[0] - target) ** 2).mean() / sigma ** 2
