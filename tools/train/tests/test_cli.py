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


def unlabeled_folder(tmp_path):
    """A folder in ../shared/data/unlabeled's layout holding the bundled map pair (no GT)."""
    folder = tmp_path / "unlabeled"
    folder.mkdir()
    src = os.path.join(DATA, "middlebury2001", "map")
    entry = {"scene": "map_copy", "left": os.path.join(src, "left.png"),
             "right": os.path.join(src, "right.png"), "p95_dx_px": 20.0}
    (folder / "index.json").write_text(json.dumps([entry]))
    return str(folder)


def test_photometric_only_run_logs_its_loss_and_drops_gt_pictures(tmp_path, capsys):
    # The bundled map pair as the only unlabeled pair: it is a picture of a --data scene, so it is
    # left out, and the training views' images (--photo-gt-images) are what the loss trains on.
    assert run(tmp_path, "--steps", "2", "--prior", "classical", "--gt-weight", "0",
               "--photo-weight", "1", "--photo-batch", "1", "--photo-gt-images",
               "--unlabeled", unlabeled_folder(tmp_path)) == 0
    out = capsys.readouterr().out
    assert "left out (a picture of a GT scene): unlabeled/map_copy" in out
    log = [json.loads(l) for l in open(tmp_path / "run" / "log.jsonl")]
    assert [r["step"] for r in log] == [1, 2]
    assert all(0.0 < r["photometric"] < 1.0 and r["loss"] > 0.0 for r in log)
    weights = str(tmp_path / "m.safetensors")
    assert train.main(["--out", str(tmp_path / "run"), "--checkpoint",
                       str(tmp_path / "run" / "last.pt"), "--export", weights]) == 0
    assert load_model(weights)[1]["loss"].startswith("photometric x 1 (trim 0.15")


def test_photometric_loss_without_pairs_is_refused(tmp_path):
    import pytest
    with pytest.raises(SystemExit, match="needs pairs"):
        run(tmp_path, "--steps", "1", "--prior", "classical", "--photo-weight", "1",
            "--unlabeled", unlabeled_folder(tmp_path))


def test_library_objective_weighs_each_kind_alike(tmp_path):
    args = train.parse_args(["--data", DATA, "--out", str(tmp_path)])
    tr = train.Trainer(args)
    tr.library_classical = {"m/a": 1.0, "m/b": 2.0, "kitti2015/k": 10.0}
    assert tr.library_objective(dict(tr.library_classical)) == 1.0
    # indoor: a halved (0.5) and b unchanged (1) -> 0.75; KITTI x1.5 -> (0.75 + 1.5) / 2
    assert abs(tr.library_objective({"m/a": 0.5, "m/b": 2.0, "kitti2015/k": 15.0}) - 1.125) < 1e-9


def test_photometric_flags_out_of_range_are_refused(capsys):
    import pytest
    for flag, value, expected in [("--photo-trim", "1", "expected in [0, 1)"),
                                  ("--photo-weight", "-1", "expected >= 0"),
                                  ("--gt-weight", "-0.5", "expected >= 0"),
                                  ("--photo-batch", "0", "expected >= 1"),
                                  ("--photo-max-width", "8", "expected >= 16")]:
        with pytest.raises(SystemExit):
            train.parse_args(["--out", "x", flag, value])
        err = capsys.readouterr().err
        assert f"{flag} {value}" in err and expected in err, err
