#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Fits a prior model to the library's FULL pipeline error (both views, left-right check,
fill, median) of the training scenes, and exports it as a weights file.

The model is `W = W_classical^s` (docs/weights-format.md, "Prior"). Its CNN's weights are set,
not trained, to compute a few image features (feature_model: gradient, gray level, texture at
three scales), and nine numbers say how they set the exponents: the classical weights' sigmas,
one base exponent per direction and one weight per feature. The end-to-end and distilled CNNs
(models/README.md) lowered the trainer's winner-takes-all error but not the full pipeline's;
these nine numbers are chosen by the full pipeline itself (stereo_dt_eval), by a coordinate
search with shrinking steps. The objective is the mean over the scene kinds (--indoor: bad-2,
--driving: D1) of the kind's mean error divided by the classical weights' mean error on the
same scenes.

  python3 tools/train/fit_prior.py --eval build/tools/eval/stereo_dt_eval \
      --data ../shared/data/stereo --data ../shared/data/train --out runs/prior4 \
      --export models/edge_prior4.safetensors
"""

import argparse
import json
import math
import os
import subprocess
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from opencv_dt_train.edge_cnn import CnnConfig, EdgeCnn  # noqa: E402
from opencv_dt_train.export import export_model  # noqa: E402

DEFAULT_INDOOR = ("middlebury2001/sawtooth,middlebury2001/bull,middlebury2001/poster,"
                  "middlebury2001/barn1,middlebury2001/map")
DEFAULT_DRIVING = "kitti2015/000000_10,tartanair/oldtown_001116,tartanair/abandonedfactory_000000"
# The parameters: the classical weights' sigmas and the exponents where all features are 0 (log
# scale), and each feature's weight in the fuse layer's logit (linear scale).
LOG_PARAMS = {"s_hor": 1.0, "s_vert": 1.0, "sigma_spatial": 60.0, "sigma_color": 60.0}
LIN_PARAMS = {"w_edge": 0.0, "w_bright": 0.0, "w_tex2": 0.0, "w_tex3": 0.0, "w_tex4": 0.0}
START = {**LOG_PARAMS, **LIN_PARAMS}
ROUNDS = ((1.5, 1.0), (1.2, 0.5), (1.1, 0.25))  # per round: factor of log params, step of linear
GRAD_GAIN = 4.0  # the features' scale: |gradient| of the normalised gray, x4, is about 0.5-1
TEX_GAIN = 0.25  # and the texture's, about 0.3-0.7 on real images (its max-pools raise it)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--eval", required=True, help="the stereo_dt_eval binary")
    p.add_argument("--data", action="append", default=[], help="index.json folder; repeatable")
    p.add_argument("--indoor", default=DEFAULT_INDOOR, help="dataset/scene,...: scored by bad-2")
    p.add_argument("--driving", default=DEFAULT_DRIVING, help="dataset/scene,...: scored by D1")
    p.add_argument("--out", required=True, help="run folder: index.json, log.jsonl, best.json")
    p.add_argument("--export", metavar="FILE", help="write the best parameters' weights file")
    p.add_argument("--rounds", type=int, default=len(ROUNDS), help="search rounds (shrinking steps)")
    p.add_argument("--max-evals", type=int, default=0,
                   help="stop the search after this many evaluations, the start included (0: no "
                        "limit); the search is deterministic, so a limit gives a reproducible file")
    return p.parse_args(argv)


def _box3(conv, cin, cout):
    """conv's output channel cout = the 3x3 mean of its input channels cin (a list)."""
    for c in cin:
        conv.weight[cout, c] = 1.0 / 9.0


def feature_model(params) -> EdgeCnn:
    """A 4-stage network (1 conv of 8 channels each) whose weights are set, not trained, to
    compute a few image features at the half resolution; the fuse layer's logit is a weighted sum
    of them, so `W_dir = W_classical^(2 sigmoid(z_dir))` with
    `z_dir = logit(s_dir / 2) + w_edge |g_dir| + w_bright gray + sum_k w_texk tex_k`:
    - stage 1: the normalised gray level and its central differences x GRAD_GAIN (ReLU of each
      sign, so the side output gets |g_x|, |g_y|);
    - stages 2-4: tex_k, the 3x3 mean of the max-pooled |g_x| + |g_y| (x TEX_GAIN), at 1/4, 1/8,
      1/16 of the input: how textured the surroundings are, at three scales."""
    model = EdgeCnn(CnnConfig(layers=[1, 1, 1, 1], widths=[8, 8, 8, 8], sigma=2.0,
                              prior="classical", prior_sigma_spatial=params["sigma_spatial"],
                              prior_sigma_color=params["sigma_color"],
                              architecture="feature prior s4-l1111-w8 (fit_prior.py)"))
    with torch.no_grad():
        for p in model.parameters():
            p.zero_()
        c1 = model.stage1.conv1.weight  # [8, 3, 3, 3]: gray = mean of the channels
        g = GRAD_GAIN / 3.0 / 2.0
        for sign, ch in ((1.0, 0), (-1.0, 1)):
            c1[ch, :, 1, 2], c1[ch, :, 1, 0] = sign * g, -sign * g            # +-g_x
            c1[ch + 2, :, 2, 1], c1[ch + 2, :, 0, 1] = sign * g, -sign * g    # +-g_y
            c1[ch + 4, :, 1, 1] = sign / 3.0                                  # +-gray
        side1 = model.side1.weight[:, :, 0, 0]
        side1[0, 0] = side1[0, 1] = 1.0   # |g_x|
        side1[1, 2] = side1[1, 3] = 1.0   # |g_y|
        side1[2, 4], side1[2, 5] = 1.0, -1.0   # gray
        _box3(model.stage2.conv1, [0, 1, 2, 3], 0)
        for s in (2, 3, 4):
            if s > 2:
                _box3(getattr(model, f"stage{s}").conv1, [0], 0)
            getattr(model, f"side{s}").weight[0, 0] = TEX_GAIN
        fuse = model.fuse.weight[:, :, 0, 0]  # [2, 32]: side s's map k is channel 8 (s-1) + k
        for ch, key, grad in ((0, "s_hor", 0), (1, "s_vert", 1)):
            model.fuse.bias[ch] = math.log(params[key] / (2.0 - params[key]))
            fuse[ch, grad] = params["w_edge"]
            fuse[ch, 2] = params["w_bright"]
            for s in (2, 3, 4):
                fuse[ch, 8 * (s - 1)] = params[f"w_tex{s}"]
    return model


def write_index(folders, names, path):
    """An index.json of exactly the named scenes (absolute paths), so that the evaluation sees
    no other scene (stereo_dt_eval's --scenes matches a name in every dataset)."""
    wanted, entries = set(names), []
    for folder in folders:
        with open(os.path.join(folder, "index.json")) as f:
            for e in json.load(f):
                if f"{e['dataset']}/{e['scene']}" in wanted:
                    for key in ("left", "right", "gt", "gt_right", "gt_noc"):
                        if e.get(key):
                            e[key] = os.path.abspath(os.path.join(folder, e[key]))
                    e["masks"] = {}
                    entries.append(e)
    missing = wanted - {f"{e['dataset']}/{e['scene']}" for e in entries}
    if missing:
        raise SystemExit(f"scenes not found in {folders}: {sorted(missing)}")
    with open(path, "w") as f:
        json.dump(entries, f, indent=1)


def library_errors(binary, index, out, weights=None):
    """{dataset/scene: bad-2 or (KITTI-style driving) D1} of the full pipeline, all GT pixels."""
    result = os.path.join(out, "eval.json")
    cmd = [binary, index, "--methods=dt", "-q", "--json=" + result]
    if weights:
        cmd.append("--weights=" + weights)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(result) as f:
        rows = json.load(f)["scenes"]
    method = "dt_learned" if weights else "dt"
    return {f"{r['dataset']}/{r['scene']}": r["regions"]["all"]["invalid_as_error"]
            for r in rows if r["method"] == method}


def objective(errors, base, kinds):
    """Mean over kinds of (the kind's mean error / the classical weights' mean error)."""
    ratios = []
    for metric, names in kinds:
        ratios.append(sum(errors[n][metric] for n in names) / sum(base[n][metric] for n in names))
    return sum(ratios) / len(ratios)


def clamp(name, value):
    if name.startswith("s_"):
        return min(max(value, 0.05), 1.95)
    return min(max(value, 1.0), 1e5) if name in LOG_PARAMS else value


def neighbours(params, name, factor, step):
    """The two trial values of one parameter: times and divided by factor (log parameters) or
    plus and minus step (linear ones)."""
    v = params[name]
    tries = (v * factor, v / factor) if name in LOG_PARAMS else (v + step, v - step)
    return [clamp(name, t) for t in tries]


class Budget(Exception):
    """The evaluation budget (--max-evals) is spent."""


def coordinate_search(score, start, rounds, max_evals=0):
    """Tries each parameter one step up and down, keeping the first improvement, until no step
    improves; then the next (smaller) round's steps. score(params) -> float (lower is better).
    Stops after max_evals calls of score (0: no limit). Returns (best params, best score)."""
    state = {"best": dict(start), "score": score(start), "calls": 1}
    try:
        for factor, step in rounds:
            _search_round(score, state, factor, step, max_evals)
    except Budget:
        pass
    return state["best"], state["score"]


def _search_round(score, state, factor, step, max_evals):
    improved = True
    while improved:
        improved = False
        for name in state["best"]:
            for value in neighbours(state["best"], name, factor, step):
                if value == state["best"][name]:
                    continue
                if max_evals and state["calls"] >= max_evals:
                    raise Budget()
                state["calls"] += 1
                trial = dict(state["best"], **{name: value})
                s = score(trial)
                if s < state["score"]:
                    state.update(best=trial, score=s)
                    improved = True
                    break


def main(argv=None):
    a = parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    indoor = [n for n in a.indoor.split(",") if n]
    driving = [n for n in a.driving.split(",") if n]
    kinds = [(metric, names) for metric, names in (("bad2", indoor), ("d1", driving)) if names]
    index = os.path.join(a.out, "index.json")
    write_index(a.data, indoor + driving, index)
    base = library_errors(a.eval, index, a.out)
    log = open(os.path.join(a.out, "log.jsonl"), "a")
    weights = os.path.join(a.out, "candidate.safetensors")

    def score(params):
        export_model(weights, feature_model(params))
        errors = library_errors(a.eval, index, a.out, weights)
        value = objective(errors, base, kinds)
        log.write(json.dumps({"params": params, "objective": value, "errors": errors}) + "\n")
        log.flush()
        print(f"{value:.4f}  " + "  ".join(f"{k} {v:.4g}" for k, v in params.items()), flush=True)
        return value

    best, value = coordinate_search(score, START, ROUNDS[:a.rounds], a.max_evals)
    with open(os.path.join(a.out, "best.json"), "w") as f:
        json.dump({"params": best, "objective": value}, f, indent=1)
    print(f"best {value:.4f}: {best}", flush=True)
    if a.export:
        export_model(a.export, feature_model(best),
                     extra={"loss": "full-pipeline error, coordinate search (fit_prior.py)",
                            "train_split": ",".join(indoor + driving),
                            "objective": f"{value:.4f}"})
        print(f"wrote {a.export}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
