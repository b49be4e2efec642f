# SPDX-License-Identifier: Apache-2.0
"""The edge CNN of docs/weights-format.md in PyTorch: module names are the file's tensor names
(stage{s}.conv{l}, side{s}, fuse), so `state_dict()` is what the library loads.

Input: uint8 image (BGR or gray, as OpenCV holds it) -> the model's channel order,
(pixel - mean) * input_scale, bilinear (align_corners=False) to ((w+1)//2, (h+1)//2); VGG-style
stages with 2x2 max-pooling (floor) before stages 2..S; a 1x1 side conv to 8 maps per stage,
upsampled bilinearly to the half resolution; fuse 1x1 to 2 maps; sigmoid; W = exp(-sigma * E);
W upsampled bilinearly to the full resolution."""

from dataclasses import asdict, dataclass, field
from typing import List

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

SIDE_MAPS = 8


def half_size(h, w):
    """The network's input size for an h x w image: ((h+1)//2, (w+1)//2) as (rows, cols)."""
    return (h + 1) // 2, (w + 1) // 2


def exponents_from_logits(z, size, sigma):
    """A prior model's exponents: half-resolution fuse maps z (B, 2, h2, w2) -> sigma * sigmoid(z)
    upsampled bilinearly (align_corners=False) to `size` (rows, cols): (B, 2, H, W)."""
    return F.interpolate(sigma * torch.sigmoid(z), size=size, mode="bilinear", align_corners=False)


@dataclass
class CnnConfig:
    layers: List[int] = field(default_factory=lambda: [1, 1, 2, 2])   # 3x3 convs per stage
    widths: List[int] = field(default_factory=lambda: [8, 16, 32, 32])
    mean: List[float] = field(default_factory=lambda: [123.68, 116.78, 103.94])  # RGB
    channel_order: str = "RGB"
    input_scale: float = 1.0 / 58.0
    sigma: float = 4.0
    architecture: str = ""
    # "classical": the network refines the classical weights (docs/weights-format.md, "Prior"):
    # W = exp(-s * (a + b * sum|dI|)), s = sigma * sigmoid(z) upsampled; sigma 2 and z = 0 give
    # exactly the classical weights.
    prior: str = ""
    prior_sigma_spatial: float = 60.0
    prior_sigma_color: float = 60.0

    def __post_init__(self):
        if len(self.layers) != len(self.widths) or not 1 <= len(self.layers) <= 5:
            raise ValueError("layers and widths: one entry per stage, 1 to 5 stages")
        if self.prior not in ("", "classical"):
            raise ValueError(f"prior {self.prior!r}: expected '' or 'classical'")
        if not self.architecture:
            self.architecture = "hed-vgg-s%d-l%s-w%s" % (
                len(self.layers), "".join(map(str, self.layers)),
                "-".join(map(str, self.widths)))

    def to_dict(self):
        return asdict(self)


class EdgeCnn(nn.Module):
    def __init__(self, cfg: CnnConfig):
        super().__init__()
        self.cfg = cfg
        cin = 3
        for s, (n, width) in enumerate(zip(cfg.layers, cfg.widths), start=1):
            stage = nn.Module()
            for l in range(1, n + 1):
                stage.add_module(f"conv{l}", nn.Conv2d(cin, width, 3, padding=1))
                cin = width
            self.add_module(f"stage{s}", stage)
            self.add_module(f"side{s}", nn.Conv2d(width, SIDE_MAPS, 1))
        self.fuse = nn.Conv2d(SIDE_MAPS * len(cfg.layers), 2, 1)
        self.reset_parameters()

    def reset_parameters(self):
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
                nn.init.zeros_(m.bias)
        # Start close to "no edges anywhere" (W = exp(-sigma * sigmoid(-4.5)) ~ 0.96, near the
        # classical weights of a flat region) so that aggregation smooths from the first step and
        # the network learns where to stop it. A prior model starts at z ~ 0: near the classical
        # weights themselves.
        nn.init.normal_(self.fuse.weight, std=0.01)
        nn.init.constant_(self.fuse.bias, 0.0 if self.cfg.prior else -4.5)

    @property
    def num_stages(self):
        return len(self.cfg.layers)

    def input_tensor(self, images: torch.Tensor) -> torch.Tensor:
        """images: (B, H, W, C) uint8/float in OpenCV order (BGR or gray) -> (B, 3, H2, W2)."""
        x = images.to(torch.float32)
        if x.dim() == 3:
            x = x.unsqueeze(-1)
        if x.shape[-1] == 1:
            x = x.expand(*x.shape[:-1], 3)
        elif self.cfg.channel_order == "RGB":
            x = x.flip(-1)
        x = x.permute(0, 3, 1, 2)
        mean = torch.tensor(self.cfg.mean, dtype=torch.float32, device=x.device).view(1, 3, 1, 1)
        x = (x - mean) * float(np.float32(self.cfg.input_scale))
        return F.interpolate(x, size=half_size(*x.shape[-2:]), mode="bilinear",
                             align_corners=False)

    def edges(self, x: torch.Tensor) -> torch.Tensor:
        """Half-resolution network input -> E (B, 2, H2, W2) in [0, 1]: E_hor, E_vert."""
        return torch.sigmoid(self.logits(x))

    def logits(self, x: torch.Tensor) -> torch.Tensor:
        """Half-resolution network input -> the fuse layer's maps (B, 2, H2, W2), before the
        sigmoid."""
        half = x.shape[-2:]
        sides = []
        for s in range(1, self.num_stages + 1):
            if s > 1:
                x = F.max_pool2d(x, 2)
            stage = getattr(self, f"stage{s}")
            for conv in stage.children():
                x = F.relu(conv(x))
            side = getattr(self, f"side{s}")(x)
            if s > 1:
                side = F.interpolate(side, size=half, mode="bilinear", align_corners=False)
            sides.append(side)
        return self.fuse(torch.cat(sides, dim=1))

    def exponents(self, images: torch.Tensor) -> torch.Tensor:
        """A prior model's full-resolution exponents s (B, 2, H, W) for images (B, H, W[, C])."""
        return exponents_from_logits(self.logits(self.input_tensor(images)), images.shape[1:3],
                                     float(np.float32(self.cfg.sigma)))

    def forward(self, images: torch.Tensor):
        """images (B, H, W[, C]) -> full-resolution (W_hor, W_vert), each (B, H, W)."""
        h, w = images.shape[1:3]
        if self.cfg.prior:
            return prior_weights(images, self.exponents(images), self.cfg.prior_sigma_spatial,
                                 self.cfg.prior_sigma_color)
        e = self.edges(self.input_tensor(images))
        sigma = float(np.float32(self.cfg.sigma))
        wgt = torch.exp(-sigma * e)
        wgt = F.interpolate(wgt, size=(h, w), mode="bilinear", align_corners=False)
        return wgt[:, 0], wgt[:, 1]

    def min_image_size(self):
        return 2 ** self.num_stages - 1


def coefficients(sigma_spatial, sigma_color):
    """The classical weights' a = sqrt(2)/sigma_s, b = sqrt(2)/sigma_c, as float32 (the library's)."""
    return np.float32(np.sqrt(2.0) / sigma_spatial), np.float32(np.sqrt(2.0) / sigma_color)


def prior_weights(images: torch.Tensor, s: torch.Tensor, sigma_spatial, sigma_color):
    """A prior model's weights (cnn::priorWeights): the classical weights of `images` (B, H, W[, C])
    to the powers s (B, 2, H, W): W = exp(-s * (a + b * sum_c |dI_c|)), 0 at x = 0 (W_hor) and
    y = 0 (W_vert)."""
    a, b = (float(v) for v in coefficients(sigma_spatial, sigma_color))
    x = images.to(torch.float32)
    if x.dim() == 3:
        x = x.unsqueeze(-1)
    sh = (x[:, :, 1:] - x[:, :, :-1]).abs().sum(-1)
    sv = (x[:, 1:] - x[:, :-1]).abs().sum(-1)
    zero_col = torch.zeros_like(s[:, 0, :, :1])
    zero_row = torch.zeros_like(s[:, 1, :1, :])
    wh = torch.cat([zero_col, torch.exp(-s[:, 0, :, 1:] * (a + b * sh))], dim=2)
    wv = torch.cat([zero_row, torch.exp(-s[:, 1, 1:, :] * (a + b * sv))], dim=1)
    return wh, wv


def classical_weights(img: np.ndarray, sigma_spatial=60.0, sigma_color=60.0):
    """The library's classical weights (src/stages/edge_weights.cpp), for comparisons:
    W = exp(-(sqrt(2)/sigma_s + sqrt(2)/sigma_c * sum_c |dI_c|)), 0 where the neighbour is missing."""
    a, b = coefficients(sigma_spatial, sigma_color)
    x = img.astype(np.int32)
    if x.ndim == 2:
        x = x[:, :, None]
    wh = np.zeros(x.shape[:2], np.float32)
    wv = np.zeros(x.shape[:2], np.float32)
    sh = np.abs(x[:, 1:] - x[:, :-1]).sum(axis=2).astype(np.float32)
    sv = np.abs(x[1:] - x[:-1]).sum(axis=2).astype(np.float32)
    wh[:, 1:] = np.exp(-(a + b * sh))
    wv[1:] = np.exp(-(a + b * sv))
    return torch.from_numpy(wh), torch.from_numpy(wv)
