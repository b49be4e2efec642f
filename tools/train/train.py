#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Trains the edge CNN of opencv_dt end to end through the domain transform and exports the
library's weights file. See tools/train/README.md for the data split and the commands that made
the shipped models.

  python3 tools/train/train.py --data ../shared/data/stereo --out runs/small
  python3 tools/train/train.py --data ../shared/data/stereo --out runs/small --resume
  python3 tools/train/train.py --out runs/small --export models/edge_cnn_small.safetensors
"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from opencv_dt_train import data as ds  # noqa: E402
from opencv_dt_train import oracle  # noqa: E402
from opencv_dt_train import pipeline as pl  # noqa: E402
from opencv_dt_train import selfsup  # noqa: E402
from opencv_dt_train import synthetic  # noqa: E402
from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn, classical_weights  # noqa: E402
from opencv_dt_train.export import export_model  # noqa: E402

DEFAULT_TRAIN = ("middlebury2001/sawtooth,middlebury2001/bull,middlebury2001/poster,"
                 "middlebury2001/barn1,middlebury2001/barn2,middlebury2001/map,sceneflow")
# Never used for training: the scenes the library's accuracy tests and docs/results.md report.
# (middlebury2003_half holds the same teddy/cones scenes and is therefore not used at all.)
DEFAULT_VAL = ("middlebury2001/tsukuba,middlebury2001/venus,middlebury2003/teddy,"
               "middlebury2003/cones,kitti2015/000046_10")


def scored_by_d1(name):
    """Whether a scene ('dataset/scene') is scored by KITTI's D1 (KITTI datasets) rather than by
    bad-2; also the kind of scene library_objective averages over."""
    return name.startswith("kitti")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--data", action="append", default=[],
                   help="dataset folder (index.json layout or KITTI 2015 training); repeatable")
    p.add_argument("--train", default=DEFAULT_TRAIN, help="training scenes/datasets")
    p.add_argument("--val", default=DEFAULT_VAL, help="validation scenes (never trained on)")
    p.add_argument("--downscale", default="sceneflow=2",
                   help="dataset=factor,...: box-downscale these datasets (and their GT)")
    p.add_argument("--sample-weight", default="sceneflow=2",
                   help="dataset=w,...: relative probability of drawing a crop from a view of "
                        "that dataset (1 for a dataset not named)")
    p.add_argument("--out", required=True, help="run folder: checkpoints, log, config")
    p.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    p.add_argument("--export", metavar="FILE", help="write the weights file of OUT/best.pt "
                   "(or --checkpoint) and exit")
    p.add_argument("--checkpoint", help="checkpoint to export (default OUT/best.pt)")
    p.add_argument("--layers", default="1,1,2,2", help="3x3 convs per stage")
    p.add_argument("--widths", default="8,16,32,32", help="channels per stage")
    p.add_argument("--sigma", type=float, default=None,
                   help="W = exp(-sigma * E); default 4, or 2 with --prior (exponent 1 at E = 0.5)")
    p.add_argument("--prior", choices=["", "classical"], default="classical",
                   help="classical: the network refines the classical weights, W = W_classical^"
                        "(sigma * E) (docs/weights-format.md); no warm start is needed. "
                        "\"\": the network predicts W itself")
    p.add_argument("--alpha", type=float, default=0.43, help="SAD weight of the cost")
    p.add_argument("--census", type=int, default=7, help="census window")
    p.add_argument("--temperature", type=float, default=60.0,
                   help="softmax of -temperature * cost (costs are in [0, 1])")
    p.add_argument("--loss", choices=["ce", "soft_error"], default="ce",
                   help="ce: the paper's softmax cross-entropy; soft_error: a smooth count of "
                        "winner-takes-all errors (sigmoid of the cost margin / --tau)")
    p.add_argument("--tau", type=float, default=0.01, help="soft_error: margin scale")
    p.add_argument("--gt-weight", type=float, default=1.0,
                   help="weight of the GT loss (--loss) of the end-to-end steps; 0: off")
    p.add_argument("--unlabeled", action="append", default=[],
                   help="folder of rectified pairs without GT (index.json with p95_dx_px, as "
                        "../shared/data/unlabeled) for the photometric loss; repeatable. Pairs "
                        "showing a picture of any scene of --data are left out")
    p.add_argument("--photo-gt-images", action="store_true",
                   help="the training views' images join the photometric loss's pairs too")
    p.add_argument("--photo-weight", type=float, default=0.0,
                   help="weight of the self-supervised photometric loss (opencv_dt_train/"
                        "selfsup.py) of the end-to-end steps; 0: off")
    p.add_argument("--photo-batch", type=int, default=2, help="unlabeled crops per step")
    p.add_argument("--photo-max-width", type=int, default=640,
                   help="unlabeled pairs are box-downscaled by an integer factor to this width")
    p.add_argument("--photo-trim", type=float, default=0.15,
                   help="fraction of each crop's pixels with the largest photometric error left "
                        "out (occlusions)")
    p.add_argument("--photo-smooth", type=float, default=0.02,
                   help="weight of the edge-aware smoothness of the soft disparity")
    p.add_argument("--synthetic-batch", type=int, default=0,
                   help="synthetic scenes (opencv_dt_train/synthetic.py: layered slanted planes "
                        "with occlusions, exact GT) made per end-to-end step, each giving both of "
                        "its views to the GT loss (--loss); 0: off")
    p.add_argument("--synthetic-ndisp", type=int, default=64,
                   help="disparity range of the synthetic scenes (crop-sized)")
    p.add_argument("--synthetic-textures", type=int, default=512,
                   help="texture patches cut (once, seeded) from the training views' left images "
                        "and the --unlabeled pairs' left images")
    p.add_argument("--exponent-mean-weight", type=float, default=0.0,
                   help="prior models: weight of (mean exponent - 1)^2 per crop and direction "
                        "added to the GT loss, so that the network moves the exponents apart "
                        "(smoother here, sharper there) rather than all together; 0: off")
    p.add_argument("--lr", type=float, default=1e-4)
    p.add_argument("--warmup-steps", type=int, default=400,
                   help="steps that first fit W to the classical weights (a start better than "
                        "random, since no pretrained HED weights exist); 0: off")
    p.add_argument("--warmup-lr", type=float, default=3e-3)
    p.add_argument("--distill-steps", type=int, default=1500,
                   help="prior models: steps regressing the network's exponents onto oracle "
                        "exponents fit to each training view's GT, before the end-to-end steps "
                        "(opencv_dt_train/oracle.py; cached in OUT/oracle)")
    p.add_argument("--distill-lr", type=float, default=1e-3)
    p.add_argument("--oracle-steps", type=int, default=150,
                   help="Adam steps of each view's oracle exponent fit")
    p.add_argument("--oracle-lr", type=float, default=0.1)
    p.add_argument("--steps", type=int, default=0,
                   help="total end-to-end optimizer steps (after any distillation)")
    p.add_argument("--epoch-steps", type=int, default=200, help="steps between validations")
    p.add_argument("--batch", type=int, default=2, help="crops per optimizer step")
    p.add_argument("--crop", default="256x160", help="crop WxH (clipped to the image)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--device", default="",
                   help="torch device (default: cuda when present, else cpu); volumes stay in host "
                        "memory and each crop moves there")
    p.add_argument("--library-eval", metavar="STEREO_DT_EVAL",
                   help="also score every validation checkpoint with the library's full pipeline "
                        "(both views, LR check, fill, median): the stereo_dt_eval binary; the "
                        "best checkpoint is then chosen by that score")
    p.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    p.add_argument("--max-seconds", type=float, default=0, help="stop after this long (0: off)")
    args = p.parse_args(argv)
    checks = [(args.gt_weight >= 0, f"--gt-weight {args.gt_weight}: expected >= 0"),
              (args.photo_weight >= 0, f"--photo-weight {args.photo_weight}: expected >= 0"),
              (args.photo_batch >= 1, f"--photo-batch {args.photo_batch}: expected >= 1"),
              (args.photo_max_width >= 16,
               f"--photo-max-width {args.photo_max_width}: expected >= 16"),
              (0 <= args.photo_trim < 1, f"--photo-trim {args.photo_trim}: expected in [0, 1)"),
              (args.photo_smooth >= 0, f"--photo-smooth {args.photo_smooth}: expected >= 0"),
              (args.exponent_mean_weight >= 0,
               f"--exponent-mean-weight {args.exponent_mean_weight}: expected >= 0"),
              (args.synthetic_batch >= 0,
               f"--synthetic-batch {args.synthetic_batch}: expected >= 0"),
              (8 <= args.synthetic_ndisp <= 256,
               f"--synthetic-ndisp {args.synthetic_ndisp}: expected in [8, 256]"),
              (args.synthetic_textures >= 1,
               f"--synthetic-textures {args.synthetic_textures}: expected >= 1")]
    for ok, message in checks:
        if not ok:
            p.error(message)
    return args


def config_from(args):
    sigma = args.sigma if args.sigma is not None else (2.0 if args.prior else 4.0)
    return CnnConfig(layers=[int(v) for v in args.layers.split(",")],
                     widths=[int(v) for v in args.widths.split(",")], sigma=sigma,
                     prior=args.prior)


def load_split(folders, names, factors, mirrored):
    scenes = [s for f in folders for s in ds.load_scenes(f)]
    views = []
    for s in ds.select(scenes, names):
        views += ds.load_views(s, factors.get(s.dataset, 1), mirrored=mirrored)
    return views


def photometric(img: np.ndarray, rng: random.Random) -> np.ndarray:
    """Brightness, contrast, gamma and per-channel gain, applied to the CNN's input only (the
    cost volume stays the library's)."""
    x = img.astype(np.float32) / 255.0
    x = x ** rng.uniform(0.8, 1.25)
    x = (x - 0.5) * rng.uniform(0.8, 1.2) + 0.5 + rng.uniform(-0.08, 0.08)
    if x.ndim == 3:
        x = x * np.array([rng.uniform(0.9, 1.1) for _ in range(x.shape[2])], np.float32)
    return np.clip(np.rint(x * 255.0), 0, 255).astype(np.uint8)


class Trainer:
    def __init__(self, args):
        self.args = args
        self.cfg = config_from(args)
        self.device = torch.device(args.device or ("cuda" if torch.cuda.is_available() else "cpu"))
        torch.manual_seed(args.seed)  # the initial weights too: a command gives one model
        self.model = EdgeCnn(self.cfg).to(self.device)
        self.opt = torch.optim.Adam(self.model.parameters(), lr=args.lr)
        self.step = 0
        self.best = math.inf
        self.history = []
        self._unlabeled = None  # unlabeled_pairs(), loaded on first use

    # --- data -------------------------------------------------------------------------------
    def load_data(self):
        a = self.args
        factors = {k: int(v) for k, v in (kv.split("=") for kv in a.downscale.split(",") if kv)}
        t0 = time.time()
        self.train_views = load_split(a.data, a.train, factors, mirrored=True)
        self.val_views = load_split(a.data, a.val, factors, mirrored=False)
        w = {k: float(v) for k, v in (kv.split("=") for kv in a.sample_weight.split(",") if kv)}
        self.sample_weights = [w.get(v.name.split("/")[0], 1.0) for v in self.train_views]
        overlap = {v.name.split("#")[0] for v in self.train_views} & {v.name for v in self.val_views}
        if overlap:
            raise SystemExit(f"scenes in both the training and the validation split: {overlap}")
        for v in self.train_views + self.val_views:
            v.volume = pl.volume_for(v, a.alpha, a.census)
        self.photo_pairs = self.load_photo_pairs()
        self.texture_bank = self.load_texture_bank()
        for v in self.val_views:
            v.classical = self.evaluate_view(v, classical_weights(v.left))
        print(f"device: {self.device}", flush=True)
        print(f"data: {len(self.train_views)} training views, {len(self.val_views)} validation "
              f"views, volumes in {time.time() - t0:.1f} s", flush=True)
        for v in self.val_views:
            print(f"  val {v.name}: classical weights {v.classical:.2f} %", flush=True)
        if a.library_eval:
            lib = self.library_classical = self.library_scores("")
            print("  library, classical weights: " + "  ".join(
                f"{k.split('/')[-1]} {v:.2f}" for k, v in lib.items()) +
                  f"  mean {float(np.mean(list(lib.values()))):.2f} %", flush=True)

    def unlabeled_pairs(self):
        """The --unlabeled folders' pairs that show no picture of any scene of the --data folders,
        loaded once for both the photometric loss and the synthetic scenes' textures."""
        if self._unlabeled is None:
            a = self.args
            if not a.unlabeled:
                self._unlabeled = []
                return self._unlabeled
            pairs = [p for f in a.unlabeled for p in selfsup.load_unlabeled(f, a.photo_max_width)]
            known = [ds.read_image(s.left, 3) for f in a.data for s in ds.load_scenes(f)]
            self._unlabeled, dropped = selfsup.drop_overlaps(pairs, known)
            if dropped:
                print(f"unlabeled pairs left out (a picture of a GT scene): {', '.join(dropped)}",
                      flush=True)
        return self._unlabeled

    def crop_size(self):
        """--crop as (width, height)."""
        cw, ch = (int(t) for t in self.args.crop.split("x"))
        return cw, ch

    def load_photo_pairs(self):
        """The photometric loss's pairs: the --unlabeled folders' pairs that show no picture of
        any scene of the --data folders, and with --photo-gt-images the training views."""
        a = self.args
        if a.photo_weight <= 0:
            return []
        pairs = list(self.unlabeled_pairs())
        if a.photo_gt_images:
            pairs += [selfsup.Pair(v.name, v.left, v.right, v.ndisp, v.volume)
                      for v in self.train_views]
        if not pairs:
            raise SystemExit("--photo-weight > 0 needs pairs: --unlabeled or --photo-gt-images")
        print(f"photometric loss: {len(pairs)} pairs", flush=True)
        return pairs

    def load_texture_bank(self):
        """The synthetic scenes' textures: patches of the training views' left images and of the
        --unlabeled pairs' left images (never of a validation scene)."""
        a = self.args
        if a.synthetic_batch <= 0:
            return []
        images = [v.left for v in self.train_views] + [p.left for p in self.unlabeled_pairs()]
        bank = synthetic.texture_bank(images, random.Random(a.seed - 3), a.synthetic_textures)
        print(f"synthetic scenes: {len(bank)} textures from {len(images)} images", flush=True)
        return bank

    def synthetic_views(self, rng):
        """Both views of a new synthetic scene of the crop's size, each as (image, volume, GT)."""
        a = self.args
        cw, ch = self.crop_size()
        out = []
        for v in synthetic.make_scene(rng, self.texture_bank, cw, ch, a.synthetic_ndisp):
            vol = pl.volume_for(v, a.alpha, a.census)
            out.append((pl.to_tensor(photometric(v.left, rng)).to(self.device), vol.to(self.device),
                        pl.to_tensor(v.gt).to(self.device)))
        return out

    def gt_loss(self, img, vol, gt):
        """The end-to-end GT loss (--loss) of one crop: (loss tensor, pixels)."""
        a = self.args
        agg, _, _ = pl.aggregate(self.model, img, vol)
        if a.loss == "ce":
            l, n = pl.loss(agg, gt, a.temperature)
        else:
            l, n = pl.soft_error_loss(agg, gt, a.tau)
        if a.exponent_mean_weight > 0 and self.cfg.prior:
            s = self.model.exponents(img.unsqueeze(0))
            l = l + a.exponent_mean_weight * ((s.mean(dim=(2, 3)) - 1.0) ** 2).sum()
        return l, n

    def photo_crop_loss(self, rng):
        """The photometric loss of one random crop of a pair without GT."""
        a = self.args
        cw, ch = self.crop_size()
        pair = rng.choice(self.photo_pairs)
        img, vol, right_wide, margin = selfsup.crop(pair, cw, ch, rng, a.alpha, a.census)
        net_input = pl.to_tensor(photometric(img, rng)).to(self.device)
        agg, _, _ = pl.aggregate(self.model, net_input, vol.to(self.device))
        return selfsup.photometric_loss(img, right_wide, margin, agg, a.temperature,
                                        trim=a.photo_trim, smooth=a.photo_smooth)

    def crop(self, rng, target=False):
        """A random training crop: (image, volume, GT), or with `target` (image, oracle exponents)
        without the vertical flip (a flipped map's vertical links would move by a row)."""
        v = rng.choices(self.train_views, weights=self.sample_weights)[0]
        cw, ch = self.crop_size()
        h, w = v.gt.shape
        cw, ch = min(cw, w), min(ch, h)
        x0, y0 = rng.randrange(0, w - cw + 1), rng.randrange(0, h - ch + 1)
        img = v.left[y0:y0 + ch, x0:x0 + cw]
        if target:
            s = torch.from_numpy(v.exponents[:, y0:y0 + ch, x0:x0 + cw].copy())
            return pl.to_tensor(photometric(img, rng)).to(self.device), s.to(self.device)
        vol = v.volume[:, y0:y0 + ch, x0:x0 + cw]
        gt = v.gt[y0:y0 + ch, x0:x0 + cw]
        # Cells of x < d have no match inside the crop; they keep the whole image's costs, which
        # is what the library computes for those pixels.
        if rng.random() < 0.5:  # a vertically flipped rectified pair is still rectified
            img, vol, gt = img[::-1], torch.flip(vol, dims=[1]), gt[::-1]
        img = photometric(img, rng)
        dev = self.device
        return pl.to_tensor(img).to(dev), vol.contiguous().to(dev), pl.to_tensor(gt.copy()).to(dev)

    # --- training ---------------------------------------------------------------------------
    def warmup(self):
        """Regresses the CNN's W onto the classical weights of the (augmented) training crops:
        edges where the image has edges, before the end-to-end loss decides which ones matter."""
        a = self.args
        if self.step > 0 or a.warmup_steps <= 0 or self.cfg.prior:  # a prior model starts there
            return
        rng = random.Random(a.seed - 1)
        opt = torch.optim.Adam(self.model.parameters(), lr=a.warmup_lr)
        t0 = time.time()
        for i in range(a.warmup_steps):
            opt.zero_grad()
            total = 0.0
            for _ in range(a.batch):
                img, _, _ = self.crop(rng)
                ch, cv_ = (t.to(self.device) for t in classical_weights(img.cpu().numpy()))
                wh, wv = self.model(img.unsqueeze(0))
                l = ((wh[0, :, 1:] - ch[:, 1:]) ** 2).mean() + ((wv[0, 1:] - cv_[1:]) ** 2).mean()
                (l / a.batch).backward()
                total += float(l) / a.batch
            opt.step()
            if (i + 1) % 100 == 0:
                print(f"warmup {i + 1:5d}  mse {total:.5f}  ({time.time() - t0:.0f} s)", flush=True)
        self.start_candidate("warmup", {"warmup": a.warmup_steps})

    def oracle_exponents(self):
        """Every training view's oracle exponents (oracle.fit_exponents), cached in OUT/oracle."""
        a = self.args
        folder = os.path.join(a.out, "oracle")
        os.makedirs(folder, exist_ok=True)
        for v in self.train_views:
            name = v.name.replace("/", "_").replace("#", "_")
            # every input of the fit is in the name: the view's cost volume (alpha, census),
            # the prior's weights and the fit's own parameters
            c = self.cfg
            path = os.path.join(folder, f"{name}_alpha{a.alpha:g}_census{a.census}"
                                        f"_prior{c.prior_sigma_spatial:g}-{c.prior_sigma_color:g}"
                                        f"_steps{a.oracle_steps}_lr{a.oracle_lr:g}"
                                        f"_tau{a.tau:g}_sigma{c.sigma:g}.npy")
            if os.path.exists(path):
                v.exponents = np.load(path)
                continue
            t0 = time.time()
            v.exponents = oracle.fit_exponents(
                pl.to_tensor(v.left), v.volume, pl.to_tensor(v.gt), steps=a.oracle_steps,
                lr=a.oracle_lr, tau=a.tau, sigma=self.cfg.sigma,
                sigma_spatial=self.cfg.prior_sigma_spatial, sigma_color=self.cfg.prior_sigma_color,
                log=lambda i, e: print(f"oracle {v.name} step {i}: WTA error {e:.2f} %",
                                       flush=True))
            np.save(path, v.exponents)
            print(f"oracle {v.name}: {time.time() - t0:.0f} s", flush=True)

    def distill(self):
        """Regresses a prior model's exponents onto the training views' oracle exponents (MSE on
        augmented crops), before the end-to-end steps."""
        a = self.args
        if self.step > 0 or a.distill_steps <= 0:
            return
        if not self.cfg.prior:
            raise SystemExit("--distill-steps needs a prior model (--prior classical)")
        self.oracle_exponents()
        rng = random.Random(a.seed - 2)
        opt = torch.optim.Adam(self.model.parameters(), lr=a.distill_lr)
        t0, running = time.time(), 0.0
        for i in range(a.distill_steps):
            opt.zero_grad()
            for _ in range(a.batch):
                img, target = self.crop(rng, target=True)
                l = oracle.distill_loss(self.model, img, target) / a.batch
                l.backward()
                running += float(l)
            opt.step()
            if (i + 1) % 100 == 0:
                print(f"distill {i + 1:5d}  mse {running / 100:.5f}  ({time.time() - t0:.0f} s)",
                      flush=True)
                running = 0.0
        self.start_candidate("distillation", {"distill": a.distill_steps})

    def start_candidate(self, what, extra):
        """Scores the model the end-to-end steps start from (after the warm start or the
        distillation) and keeps it as the best so far: the end-to-end steps must beat it."""
        a = self.args
        val = self.validate()
        mean = float(np.mean(list(val.values())))
        print(f"after {what}: " + "  ".join(f"{k.split('/')[-1]} {v:.2f}" for k, v in val.items()) +
              f"  mean {mean:.2f} %", flush=True)
        rec = {"step": 0, **extra, "val": val, "val_mean": mean}
        if a.library_eval:
            rec["library"] = self.library_scores()
            mean = rec["library_mean"] = self.library_objective(rec["library"])
            print(f"             library, against the classical weights {mean:.4f}", flush=True)
        self.history.append(rec)
        self.best = mean  # the warm start is a candidate: end-to-end steps must beat it
        self.save("best.pt")

    def train(self):
        a = self.args
        rng = random.Random(a.seed + self.step)
        torch.manual_seed(a.seed + self.step)
        t_start = time.time()
        log = open(os.path.join(a.out, "log.jsonl"), "a")
        while self.step < a.steps:
            t0 = time.time()
            running, n, photo_sum = 0.0, 0, 0.0
            self.model.train()
            for _ in range(a.epoch_steps):
                if self.step >= a.steps:
                    break
                self.opt.zero_grad()
                total = 0.0
                for _ in range(a.batch if a.gt_weight > 0 else 0):
                    l, npx = self.gt_loss(*self.crop(rng))
                    if npx:
                        (a.gt_weight * l / a.batch).backward()
                        total += a.gt_weight * float(l) / a.batch
                for _ in range(a.synthetic_batch):
                    views = self.synthetic_views(rng)
                    for crop in views:
                        l, npx = self.gt_loss(*crop)
                        if npx:
                            (l / (a.synthetic_batch * len(views))).backward()
                            total += float(l) / (a.synthetic_batch * len(views))
                for _ in range(a.photo_batch if a.photo_weight > 0 else 0):
                    l, photo = self.photo_crop_loss(rng)
                    (a.photo_weight * l / a.photo_batch).backward()
                    total += a.photo_weight * float(l) / a.photo_batch
                    photo_sum += photo / a.photo_batch
                self.opt.step()
                self.step += 1
                running += total
                n += 1
            val = self.validate()
            mean = float(np.mean(list(val.values())))
            rec = {"step": self.step, "loss": running / max(1, n), "val": val, "val_mean": mean,
                   "seconds": time.time() - t0}
            if a.photo_weight > 0:
                rec["photometric"] = photo_sum / max(1, n)
            if a.library_eval:
                rec["library"] = self.library_scores()
                mean = rec["library_mean"] = self.library_objective(rec["library"])
            self.history.append(rec)
            log.write(json.dumps(rec) + "\n")
            log.flush()
            photo = f"  photometric {rec['photometric']:.4f}" if "photometric" in rec else ""
            print(f"step {self.step:6d}  loss {rec['loss']:.4f}{photo}  val " +
                  "  ".join(f"{k.split('/')[-1]} {v:.2f}" for k, v in val.items()) +
                  f"  mean {rec['val_mean']:.2f} %  ({rec['seconds']:.0f} s)", flush=True)
            if a.library_eval:
                print("             library " + "  ".join(
                    f"{k.split('/')[-1]} {v:.2f}" for k, v in rec["library"].items()) +
                      f"  against the classical weights {mean:.4f}", flush=True)
            self.save("last.pt")
            if mean < self.best:
                self.best = mean
                self.save("best.pt")
            if a.max_seconds and time.time() - t_start > a.max_seconds:
                print("time limit reached", flush=True)
                break

    def library_scores(self, weights_file=None):
        """The library's own numbers for the validation scenes (bad-2, KITTI D1; all pixels
        with GT) with the current model, or with the classical weights when weights_file is ''."""
        a = self.args
        tmp = os.path.join(a.out, "library_eval")
        os.makedirs(tmp, exist_ok=True)
        method = "dt"
        cmd = [a.library_eval, ",".join(a.data), "--methods=dt", "-q",
               "--scenes=" + ",".join(v.name.split("/")[-1] for v in self.val_views),
               "--json=" + os.path.join(tmp, "eval.json")]
        if weights_file is None:
            weights_file = os.path.join(tmp, "model.safetensors")
            export_model(weights_file, self.model, alpha=a.alpha, census_window=a.census,
                         temperature=a.temperature)
        if weights_file:
            cmd.append("--weights=" + weights_file)
            method = "dt_learned"
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(os.path.join(tmp, "eval.json")) as f:
            res = json.load(f)
        out = {}
        wanted = {v.name for v in self.val_views}  # --scenes matches names in every dataset
        for r in res["scenes"]:
            name = f"{r['dataset']}/{r['scene']}"
            if r["method"] == method and name in wanted:
                m = r["regions"]["all"]["invalid_as_error"]
                out[name] = m["d1" if scored_by_d1(name) else "bad2"]
        return out

    def library_objective(self, scores):
        """What chooses the best checkpoint with --library-eval: each scene's error over the
        classical weights' (issue #14 compares the two), averaged per kind of scene (KITTI D1,
        the others bad-2), then over the kinds, so that neither kind outweighs the other;
        1 = the classical weights."""
        kinds = {}
        for name, v in scores.items():
            ratio = v / max(self.library_classical[name], 1e-6)
            kinds.setdefault(scored_by_d1(name), []).append(ratio)
        return float(np.mean([np.mean(r) for r in kinds.values()]))

    @torch.no_grad()
    def evaluate_view(self, v, weights=None):
        if weights is None:
            self.model.eval()
            agg, _, _ = pl.aggregate(self.model, pl.to_tensor(v.left).to(self.device),
                                     v.volume.to(self.device))
        else:
            agg = pl.aggregate_with([w.to(self.device) for w in weights], v.volume.to(self.device))
        disp = pl.wta(agg)
        return pl.errors(disp, pl.to_tensor(v.gt).to(self.device), kitti=scored_by_d1(v.name))

    def validate(self):
        return {v.name: self.evaluate_view(v) for v in self.val_views}

    # --- checkpoints ------------------------------------------------------------------------
    def save(self, name):
        torch.save({"model": self.model.state_dict(), "opt": self.opt.state_dict(),
                    "step": self.step, "best": self.best, "config": self.cfg.to_dict(),
                    "args": vars(self.args), "history": self.history},
                   os.path.join(self.args.out, name))

    def load(self, path):
        ck = torch.load(path, map_location=self.device)
        self.model.load_state_dict(ck["model"])
        self.opt.load_state_dict(ck["opt"])
        self.step, self.best, self.history = ck["step"], ck["best"], ck.get("history", [])
        return ck


def loss_description(a, steps):
    """What trained the exported checkpoint (the weights file's "loss")."""
    end_to_end = a.get("loss", "ce") + ("" if a.get("loss", "ce") == "ce" else f" (tau {a.get('tau')})")
    if not a.get("gt_weight", 1.0):
        end_to_end = ""
    if a.get("synthetic_batch", 0) > 0:
        synth = (f"{a.get('loss', 'ce')} on {a['synthetic_batch']} synthetic scene(s) a step "
                 f"(both views)")
        end_to_end = f"{end_to_end} + {synth}" if end_to_end else synth
    if a.get("photo_weight", 0.0) > 0:
        photo = (f"photometric x {a['photo_weight']:g} (trim {a.get('photo_trim')}, smoothness "
                 f"{a.get('photo_smooth')})")
        end_to_end = f"{end_to_end} + {photo}" if end_to_end else photo
    if not a.get("distill_steps", 0):
        return end_to_end
    distilled = f"MSE to oracle exponents ({a['distill_steps']} steps)"
    return distilled if steps == 0 else distilled + ", then " + end_to_end


def main(argv=None):
    args = parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    os.makedirs(args.out, exist_ok=True)
    if args.export:
        path = args.checkpoint or os.path.join(args.out, "best.pt")
        ck = torch.load(path, map_location="cpu")
        model = EdgeCnn(CnnConfig(**ck["config"]))
        model.load_state_dict(ck["model"])
        a = ck["args"]
        last = ck["history"][-1] if ck.get("history") else {}
        export_model(args.export, model, alpha=a["alpha"], census_window=a["census"],
                     temperature=a["temperature"],
                     extra={"trained_steps": ck["step"],
                            "warmup_steps": 0 if model.cfg.prior else a.get("warmup_steps", 0),
                            "distill_steps": a.get("distill_steps", 0),
                            "loss": loss_description(a, ck["step"]),
                            "train_split": a["train"],
                            "val_split": a["val"],
                            "val_error_percent": json.dumps(last.get("val", {}))})
        print(f"wrote {args.export} from {path} (step {ck['step']})")
        return 0
    if not args.data:
        raise SystemExit("--data FOLDER is required for training")
    tr = Trainer(args)
    if args.resume and os.path.exists(os.path.join(args.out, "last.pt")):
        tr.load(os.path.join(args.out, "last.pt"))
        print(f"resumed at step {tr.step}", flush=True)
    with open(os.path.join(args.out, "args.json"), "w") as f:
        json.dump(vars(args), f, indent=1)
    tr.load_data()
    tr.warmup()
    tr.distill()
    tr.train()
    return 0


if __name__ == "__main__":
    sys.exit(main())
