# SPDX-License-Identifier: Apache-2.0
"""samples/python/stereo_dt_match.py does what samples/stereo_dt_match.cpp does: the same files
(PFM, KITTI PNG, colour map) and the same evaluation line for the same flags."""
import os
import re

import cv2
import numpy as np
import pytest

import opencv_dt
from conftest import DATA, pair_by_scene, py_sample, run, run_sample


def both_samples(cpp_sample, tmp_path, pair, flags, disparity_ext):
    """Runs both samples on `pair` with `flags`, each writing a disparity (.pfm or .png) and a
    colour map; returns, per sample, its stdout and the paths of its files."""
    results = {}
    for name, command in (("cpp", [cpp_sample]), ("py", py_sample())):
        files = {"disparity": str(tmp_path / f"{name}.{disparity_ext}"),
                 "color": str(tmp_path / f"{name}_color.png")}
        out = run(command + [os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]),
                             *flags, f"--disparity={files['disparity']}", f"--color={files['color']}"])
        results[name] = (out, files)
    return results


def assert_same_files(results):
    for key in ("disparity", "color"):
        expected = cv2.imread(results["cpp"][1][key], cv2.IMREAD_UNCHANGED)
        got = cv2.imread(results["py"][1][key], cv2.IMREAD_UNCHANGED)
        assert expected is not None and got is not None, key
        assert got.dtype == expected.dtype and np.array_equal(got, expected), key


def line(stdout, prefix):
    found = [l for l in stdout.splitlines() if l.startswith(prefix)]
    assert len(found) == 1, stdout
    return found[0]


def test_same_files_and_metrics_as_the_cpp_sample(cpp_sample, tmp_path):
    pair = pair_by_scene("teddy")
    flags = ["--max-disparity=60", f"--gt={os.path.join(DATA, pair['gt'])}", "--gt-scale=4"]
    results = both_samples(cpp_sample, tmp_path, pair, flags, "pfm")
    cpp_out, py_out = results["cpp"][0], results["py"][0]
    assert line(py_out, "ground truth:") == line(cpp_out, "ground truth:")
    assert re.match(r"ground truth: \d+ pixels  bad-1 [0-9.]+%  bad-2 [0-9.]+%  bad-3 [0-9.]+%  "
                    r"D1 [0-9.]+%  EPE [0-9.]+ px$", line(py_out, "ground truth:"))
    assert line(py_out, "device:") == line(cpp_out, "device:")
    assert re.match(r"compute\(\): [0-9.]+ ms for 450x375, 60 disparities from 0$", line(py_out, "compute():"))
    assert_same_files(results)
    assert cv2.imread(results["py"][1]["disparity"], cv2.IMREAD_UNCHANGED).dtype == np.float32


@pytest.mark.parametrize("flags,ext", [(["--no-lr", "--cpu"], "pfm"), (["--no-lr", "--min-disparity=3"], "png")],
                         ids=["no-lr cpu pfm", "range kitti png"])
def test_same_files_as_the_cpp_sample_with_flags(cpp_sample, tmp_path, flags, ext):
    pair = pair_by_scene("tsukuba")
    results = both_samples(cpp_sample, tmp_path, pair, ["--max-disparity=16", *flags], ext)
    assert_same_files(results)
    if ext == "png":  # KITTI: uint16 disparity * 256, 0 where there is none (x < 3, no fill)
        png = cv2.imread(results["py"][1]["disparity"], cv2.IMREAD_UNCHANGED)
        assert png.dtype == np.uint16 and (png[:, :3] == 0).all() and (png[:, 3:] > 0).mean() > 0.9
    assert line(results["py"][0], "device:") == line(results["cpp"][0], "device:")


def test_weights_print_the_model_and_the_stages_like_the_cpp_sample(cpp_sample, tmp_path):
    pair = pair_by_scene("tsukuba")
    weights = f"--weights={opencv_dt.StereoDTMatcher.builtinWeights()}"
    args = [os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]), "--max-disparity=16", weights]
    cpp_out, py_out = run([cpp_sample, *args]), run(py_sample(*args))
    assert line(py_out, "model:") == line(cpp_out, "model:")

    def stages(out):
        return [l.split("  ")[1] for l in out.splitlines() if re.match(r"  \S.* ms", l) and "memory" not in l]
    assert stages(py_out) == stages(cpp_out) and "left view: census" in stages(py_out)[0]


def test_errors_exit_with_1_and_a_message(tmp_path):
    missing = str(tmp_path / "missing.png")
    rc, _, err = run_sample(py_sample(missing, missing))
    assert rc == 1 and f"cannot read {missing}" in err
    pair = pair_by_scene("tsukuba")
    rc, _, err = run_sample(py_sample(os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]),
                                      "--max-disparity=0"))
    assert rc == 1 and "error: StereoDTMatcher: numDisparities = 0 is out of range" in err


def write_pfm(path, values, scale):
    """A one-channel PFM of `values` (rows top-down) with this scale field: > 0 = big-endian."""
    with open(path, "wb") as f:
        f.write(b"Pf\n%d %d\n%s\n" % (values.shape[1], values.shape[0], str(scale).encode()))
        f.write(np.ascontiguousarray(values[::-1], ">f4" if scale > 0 else "<f4").tobytes())


def venus_args(*flags):
    pair = pair_by_scene("venus")
    return [os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]), "--max-disparity=20", *flags]


def test_pfm_ground_truth_scale_is_only_its_byte_order(cpp_sample, tmp_path):
    # venus's GT (disparity * 8) as a big-endian PFM whose scale field says 4: both samples divide
    # by --gt-scale=8 only, so the line is that of the PGM (cv2.imread would divide by 4 too).
    stored = cv2.imread(os.path.join(DATA, pair_by_scene("venus")["gt"]), cv2.IMREAD_UNCHANGED)
    write_pfm(tmp_path / "gt.pfm", stored.astype(np.float32), 4.0)
    pfm_args = venus_args(f"--gt={tmp_path / 'gt.pfm'}", "--gt-scale=8")
    pgm_args = venus_args(f"--gt={os.path.join(DATA, pair_by_scene('venus')['gt'])}", "--gt-scale=8")
    py_line = line(run(py_sample(*pfm_args)), "ground truth:")
    assert py_line == line(run([cpp_sample, *pfm_args]), "ground truth:")
    assert py_line == line(run(py_sample(*pgm_args)), "ground truth:")
    assert float(re.search(r"bad-1 ([0-9.]+)%", py_line).group(1)) < 20, py_line


@pytest.mark.parametrize("flags", [["--no-lr"], ["--no-lr", "--min-disparity=3"]], ids=["no-lr", "no-lr min 3"])
def test_metrics_count_pixels_without_a_disparity_like_the_cpp_sample(cpp_sample, flags):
    # --min-disparity=3 leaves x < 3 without a disparity: bad for every threshold, out of EPE.
    args = venus_args(f"--gt={os.path.join(DATA, pair_by_scene('venus')['gt'])}", "--gt-scale=8", *flags)
    assert line(run(py_sample(*args)), "ground truth:") == line(run([cpp_sample, *args]), "ground truth:")


def test_ground_truth_without_a_disparity_is_an_error(cpp_sample, tmp_path):
    left = cv2.imread(venus_args()[0])
    write_pfm(tmp_path / "zero.pfm", np.zeros(left.shape[:2], np.float32), -1.0)
    args = venus_args(f"--gt={tmp_path / 'zero.pfm'}")
    for command in ([cpp_sample, *args], py_sample(*args)):
        rc, out, err = run_sample(command)
        assert rc == 1 and "has no pixel with a disparity" in err and "ground truth:" not in out, command


@pytest.mark.parametrize("scale", ["0", "-1", "nan", "inf", "2e9"])
def test_bad_gt_scale_exits_with_1_and_a_message(scale):
    rc, _, err = run_sample(py_sample(*venus_args(f"--gt-scale={scale}")))
    assert rc == 1 and f"--gt-scale={scale}: expected a number in [1e-09, 1e+09]" in err
    assert "Traceback" not in err
