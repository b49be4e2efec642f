# SPDX-License-Identifier: Apache-2.0
"""A prior model (CnnConfig.prior = "classical", docs/weights-format.md): it starts exactly at
the classical weights, trains every layer, exports its prior, and the library runs the export."""
import numpy as np
import torch

from opencv_dt_train import safetensors_io as st
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn, classical_weights
from opencv_dt_train.export import export_model, load_model
from test_export import run_sample


def prior_model(seed=5):
    torch.manual_seed(seed)
    return EdgeCnn(CnnConfig(prior="classical", sigma=2.0))


def test_untrained_prior_model_is_the_classical_weights_and_trains_every_layer():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
    model = prior_model()
    torch.nn.init.zeros_(model.fuse.weight)  # z = 0: exponent sigma * 0.5 = 1
    wh, wv = model(torch.from_numpy(img).unsqueeze(0))
    ch, cv = classical_weights(img)
    # (the upsampled exponent is 1 within rounding: 1e-5 relative)
    assert torch.allclose(wh[0], ch, rtol=1e-5, atol=0) and torch.allclose(wv[0], cv, rtol=1e-5, atol=0)
    assert float(ch.max()) > float(ch[:, 1:].min()) > 0  # a real edge map, not a constant
    # Away from z = 0 the loss reaches the first convolution; links without a neighbour are 0.
    torch.nn.init.normal_(model.fuse.weight, std=0.1)
    wh, wv = model(torch.from_numpy(img).unsqueeze(0))
    (wh.mean() + wv.mean()).backward()
    g = model.stage1.conv1.weight.grad
    assert g is not None and torch.isfinite(g).all() and float(g.abs().sum()) > 0
    assert float(wh[0, :, 0].abs().max()) == 0 and float(wv[0, 0].abs().max()) == 0
    assert not torch.allclose(wh[0], ch, rtol=1e-3)  # the exponents act


def test_prior_export_round_trips_and_the_library_runs_it(tmp_path):
    model = prior_model()
    path = str(tmp_path / "prior.safetensors")
    export_model(path, model)
    _, meta = st.read(path)
    assert (meta["prior"], meta["prior_sigma_spatial"], meta["prior_sigma_color"]) == ("classical", "60", "60")
    back, _ = load_model(path)
    assert back.cfg.prior == "classical"
    x = torch.randint(0, 256, (1, 21, 30, 3), dtype=torch.uint8)
    assert all(torch.equal(a, b) for a, b in zip(back(x), model(x)))
    r = run_sample(path, tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "refining the classical weights" in r.stdout + r.stderr
