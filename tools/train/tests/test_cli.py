# SPDX-License-Identifier: Apache-2.0
"""The trainer's command line: training writes checkpoints and a log, --resume continues from the
last checkpoint, --export writes a weights file the exporter reads back."""
import json
import os

import torch

import train
from conftest import DATA
from opencv_dt_train.export import load_model


def run(tmp_path, *extra):
    return train.main(["--data", DATA, "--out", str(tmp_path / "run"), "--train", "middlebury2001/map",
                       "--val", "middlebury2001/tsukuba", "--layers", "1,1", "--widths", "4,8",
                       "--crop", "64x48", "--batch", "1", "--epoch-steps", "1", "--warmup-steps", "1",
                       "--threads", "1", "--prior", "", "--distill-steps", "0", *extra])


def test_train_resume_export(tmp_path):
    assert run(tmp_path, "--steps", "2") == 0
    out = tmp_path / "run"
    log = [json.loads(l) for l in open(out / "log.jsonl")]
    assert [r["step"] for r in log] == [1, 2]
    assert all("middlebury2001/tsukuba" in r["val"] for r in log)
    assert torch.load(out / "last.pt")["step"] == 2

    assert run(tmp_path, "--steps", "3", "--resume") == 0
    ck = torch.load(out / "last.pt")
    assert ck["step"] == 3
    assert [r["step"] for r in ck["history"]] == [0, 1, 2, 3]  # 0: after the warm start

    weights = str(tmp_path / "m.safetensors")
    assert train.main(["--out", str(out), "--checkpoint", str(out / "last.pt"), "--export", weights]) == 0
    model, meta = load_model(weights)
    assert meta["trained_steps"] == "3" and meta["val_split"] == "middlebury2001/tsukuba"
    assert model.cfg.layers == [1, 1] and model.cfg.widths == [4, 8]
    for k, v in ck["model"].items():
        assert torch.equal(model.state_dict()[k], v), k


def test_library_eval_scores_with_the_librarys_pipeline(tmp_path):
    exe = os.environ.get("OPENCV_DT_EVAL")
    assert exe, "OPENCV_DT_EVAL must name the built stereo_dt_eval (ctest sets it)"
    args = train.parse_args(["--data", DATA, "--out", str(tmp_path), "--train", "middlebury2001/map",
                             "--val", "middlebury2001/tsukuba", "--layers", "1", "--widths", "4",
                             "--prior", "", "--library-eval", exe])
    tr = train.Trainer(args)
    tr.val_views = train.load_split(args.data, args.val, {}, mirrored=False)
    classical = tr.library_scores("")
    learned = tr.library_scores()
    assert list(classical) == ["middlebury2001/tsukuba"] == list(learned)
    # The classical weights on tsukuba: the library's full pipeline (docs/results.md: 5.21 %).
    assert 4.0 < classical["middlebury2001/tsukuba"] < 6.5
    # An untrained one-layer network (W ~ 0.96 everywhere): a valid, different, worse score.
    assert classical["middlebury2001/tsukuba"] < learned["middlebury2001/tsukuba"] <= 100.0
