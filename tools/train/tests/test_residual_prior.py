"""The residual-on-classical experiment (experiments/residual_prior.py) starts at the classical
weights and trains every layer."""
import os
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "experiments"))

from opencv_dt_train.edge_cnn import CnnConfig, classical_weights  # noqa: E402
from residual_prior import ResidualEdgeCnn  # noqa: E402


def test_untrained_residual_is_the_classical_weights_and_trains_every_layer():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
    model = ResidualEdgeCnn(CnnConfig())
    torch.nn.init.zeros_(model.fuse.weight)  # z = 0 exactly: exponent 1
    wh, wv = model(torch.from_numpy(img).unsqueeze(0))
    ch, cv = classical_weights(img)
    assert torch.allclose(wh[0], ch, rtol=1e-6, atol=0) and torch.allclose(wv[0], cv, rtol=1e-6, atol=0)
    assert float(ch.max()) > float(ch[:, 1:].min()) > 0  # a real edge map, not a constant
    # Away from z = 0 the loss reaches the first convolution, and links without a neighbour
    # stay 0 with finite gradients.
    torch.nn.init.normal_(model.fuse.weight, std=0.1)
    wh, wv = model(torch.from_numpy(img).unsqueeze(0))
    (wh.mean() + wv.mean()).backward()
    g = model.stage1.conv1.weight.grad
    assert g is not None and torch.isfinite(g).all() and float(g.abs().sum()) > 0
    assert float(wh[0, :, 0].abs().max()) == 0 and float(wv[0, 0].abs().max()) == 0
