"""Experiment, not a model format the library runs: the edge CNN as a residual on the classical
weights (models/README.md, "What was tried"),

    W = W_classical ** (2 * sigmoid(z)),

with z the fuse layer's two maps bilinearly upsampled to the full resolution and W_classical
the library's classical weights (sigma_s = sigma_c = 60) of the same image. z = 0 gives
exponent 1, so the untrained network (fuse weights ~0, bias 0) is exactly the classical weights
and needs no warm start; training can only move away from them where the loss asks for it.

    /usr/bin/python3 tools/train/experiments/residual_prior.py --data ../shared/data/stereo \\
        --out runs/residual --loss ce --warmup-steps 0 --steps 200 --epoch-steps 50 --threads 2

takes every option of train.py (whose Trainer it runs with this model). Exported files would
need library support (a "prior" metadata key and the combining step) that does not exist yet."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn as nn  # noqa: E402
import torch.nn.functional as F  # noqa: E402

import train  # noqa: E402
from opencv_dt_train.edge_cnn import EdgeCnn  # noqa: E402


def classical_weights_batch(images: torch.Tensor, sigma_spatial=60.0, sigma_color=60.0):
    """edge_cnn.classical_weights for a batch (B, H, W[, C]) of images, as tensors (B, H, W)."""
    a = float(np.float32(np.sqrt(2.0) / sigma_spatial))
    b = float(np.float32(np.sqrt(2.0) / sigma_color))
    x = images.to(torch.float32)
    if x.dim() == 3:
        x = x.unsqueeze(-1)
    sh = (x[:, :, 1:] - x[:, :, :-1]).abs().sum(-1)
    sv = (x[:, 1:] - x[:, :-1]).abs().sum(-1)
    wh = torch.zeros(x.shape[:3], device=x.device)
    wv = torch.zeros(x.shape[:3], device=x.device)
    wh[:, :, 1:] = torch.exp(-(a + b * sh))
    wv[:, 1:] = torch.exp(-(a + b * sv))
    return wh, wv


class ResidualEdgeCnn(EdgeCnn):
    def reset_parameters(self):
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
                nn.init.zeros_(m.bias)
        nn.init.normal_(self.fuse.weight, std=0.01)  # near z = 0: near the classical weights
        nn.init.zeros_(self.fuse.bias)

    def forward(self, images: torch.Tensor):
        h, w = images.shape[1:3]
        z = F.interpolate(self.logits(self.input_tensor(images)), size=(h, w), mode="bilinear",
                          align_corners=False)
        e = 2.0 * torch.sigmoid(z)
        ch, cv = classical_weights_batch(images)
        # 0 ** e is 0 for e > 0, but its gradient is not finite: keep the missing links at 0.
        wh = torch.where(ch > 0, ch.clamp_min(1e-30) ** e[:, 0], torch.zeros_like(ch))
        wv = torch.where(cv > 0, cv.clamp_min(1e-30) ** e[:, 1], torch.zeros_like(cv))
        return wh, wv


def main(argv=None):
    train.EdgeCnn = ResidualEdgeCnn
    return train.main(argv)


if __name__ == "__main__":
    sys.exit(main())
