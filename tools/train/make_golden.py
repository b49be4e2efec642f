#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the trainer's outputs on a bundled crop for a fixed model, for the C++ parity test
(tests/test_training_parity.cpp): the C++ library must compute the same edge weights, cost
volume, aggregated costs and disparities as the trainer, which proves it runs the model that was
trained.

  python3 tools/train/make_golden.py            # rewrites tests/data/golden/golden_*
  python3 tools/train/make_golden.py --prior    # the prior model's set: golden_prior_*

Files: golden_model.safetensors (the library's weights format: a seeded model with edges strong
enough to matter) and golden_outputs.safetensors (tensors below, metadata: ndisp, alpha, census);
with --prior, golden_prior_model/outputs.safetensors for a model refining the classical weights
(docs/weights-format.md, "Prior")."""

import argparse
import os
import sys

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from opencv_dt_train import cost_volume as cv  # noqa: E402
from opencv_dt_train import data as ds  # noqa: E402
from opencv_dt_train import pipeline as pl  # noqa: E402
from opencv_dt_train import safetensors_io as st  # noqa: E402
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn  # noqa: E402
from opencv_dt_train.export import export_model  # noqa: E402

REPO = os.path.dirname(os.path.dirname(HERE))
SLICES = [0, 3, 7, 15]


def golden_model(seed=7, prior=False):
    torch.manual_seed(seed)
    m = EdgeCnn(CnnConfig(layers=[1, 1, 2, 2], widths=[8, 16, 32, 32],
                          architecture="golden-prior" if prior else "golden",
                          prior="classical" if prior else "", sigma=2.0 if prior else 4.0))
    with torch.no_grad():  # a fuse layer that puts W all over [exp(-sigma), 1] (prior: s over
        m.fuse.weight.normal_(0.0, 0.6)  # most of [0, 2], around the classical weights' 1)
        m.fuse.bias.fill_(0.0 if prior else -0.5)
    return m


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--data", default=os.path.join(REPO, "data"))
    p.add_argument("--out", default=os.path.join(REPO, "tests", "data", "golden"))
    p.add_argument("--scene", default="middlebury2001/tsukuba")
    p.add_argument("--crop", default="120,90,97,61", help="x,y,w,h (odd sizes on purpose)")
    p.add_argument("--ndisp", type=int, default=16)
    p.add_argument("--prior", action="store_true", help="the prior model's set (golden_prior_*)")
    a = p.parse_args(argv)
    prefix = "golden_prior" if a.prior else "golden"
    x, y, w, h = (int(v) for v in a.crop.split(","))
    scene = ds.select(ds.load_scenes(a.data), a.scene)[0]
    left = ds.read_image(scene.left, scene.channels)[y:y + h, x:x + w].copy()
    right = ds.read_image(scene.right, scene.channels)[y:y + h, x:x + w].copy()
    alpha, census = 0.43, 7
    model = golden_model(prior=a.prior)
    model.eval()
    os.makedirs(a.out, exist_ok=True)
    export_model(os.path.join(a.out, prefix + "_model.safetensors"), model, alpha=alpha,
                 census_window=census, temperature=60.0)
    with torch.no_grad():
        vol = cv.cost_volume(left, right, a.ndisp, 0, alpha, census)
        agg, wh, wv = pl.aggregate(model, pl.to_tensor(left), vol)
        disp = pl.wta(agg)
    tensors = {"left": left, "right": right, "w_hor": wh.numpy(), "w_vert": wv.numpy(),
               "cost_slices": vol[SLICES].numpy(), "aggregated_slices": agg[SLICES].numpy(),
               "slice_index": np.array(SLICES, np.int32), "disparity": disp.numpy()}
    st.write(os.path.join(a.out, prefix + "_outputs.safetensors"), tensors,
             {"ndisp": a.ndisp, "alpha": st.fmt(alpha), "census_window": census,
              "scene": a.scene, "crop": a.crop,
              "generator": "tools/train/make_golden.py"})
    print(f"wrote {a.out}: {w}x{h} crop of {a.scene}, D={a.ndisp}, W in "
          f"[{float(wh[:, 1:].min()):.3f}, {float(wh.max()):.3f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
