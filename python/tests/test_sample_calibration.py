# SPDX-License-Identifier: Apache-2.0
"""The Python sample's calibration reader (samples/python/stereo_calibration.py) on each format,
with the values of the datasets' own files, and on broken files, whose errors must name the file,
the line or key and what is expected (as tests/sample/test_stereo_calibration.cpp for C++)."""
import cv2
import numpy as np
import pytest

import sample_scene
from sample_error import SampleError
from stereo_calibration import load_calibration, read_calibration, read_opencv_rectification, reprojection_matrix

# KITTI raw 2011_09_26 calib_cam_to_cam.txt (excerpt).
KITTI_RAW = (
    "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\nS_rect_02: 1.242000e+03 3.750000e+02\n"
    "P_rect_02: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 "
    "1.728540e+02 2.163791e-01 0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n"
    "P_rect_03: 7.215377e+02 0.000000e+00 6.095593e+02 -3.395242e+02 0.000000e+00 7.215377e+02 "
    "1.728540e+02 2.199936e+00 0.000000e+00 0.000000e+00 1.000000e+00 2.729905e-03\n")

# KITTI odometry sequence 00 calib.txt (P0 and P1 are the grey cameras, Tr left out).
KITTI_P2 = ("P2: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 4.538225000000e+01 0.000000000000e+00 "
            "7.188560000000e+02 1.852157000000e+02 -1.130887000000e-01 0.000000000000e+00 0.000000000000e+00 "
            "1.000000000000e+00 3.779761000000e-03\n")
KITTI_P3 = ("P3: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.372877000000e+02 0.000000000000e+00 "
            "7.188560000000e+02 1.852157000000e+02 2.369057000000e+00 0.000000000000e+00 0.000000000000e+00 "
            "1.000000000000e+00 4.915215000000e-03\n")
KITTI_P0 = ("P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
            "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
            "1.000000000000e+00 0.000000000000e+00\n")
KITTI_ODOMETRY = KITTI_P0 + KITTI_P2 + KITTI_P3

# Middlebury 2014 Adirondack calib.txt.
MIDDLEBURY = ("cam0=[4161.221 0 1445.577; 0 4161.221 984.686; 0 0 1]\n"
              "cam1=[4161.221 0 1654.636; 0 4161.221 984.686; 0 0 1]\n"
              "doffs=209.059\nbaseline=176.252\nwidth=2880\nheight=1988\nndisp=290\nisint=0\nvmin=33\nvmax=218\n"
              "dyavg=0.408\ndymax=1.923\n")


def error_of(f, *args):
    with pytest.raises(SampleError) as e:
        f(*args)
    return str(e.value)


@pytest.mark.parametrize("text,fmt,focal,cx,cy,doffs,baseline,metres", [
    (KITTI_RAW, "kitti-raw", 721.5377, 609.5593, 172.854, 0.0, (44.85728 + 339.5242) / 721.5377, 1.0),
    (KITTI_ODOMETRY, "kitti", 718.856, 607.1928, 185.2157, 0.0, (45.38225 + 337.2877) / 718.856, 1.0),
    (MIDDLEBURY, "middlebury2014", 4161.221, 1445.577, 984.686, 209.059, 176.252, 1e-3),
], ids=["kitti raw calib_cam_to_cam", "kitti calib.txt", "middlebury 2014"])
def test_text_formats(tmp_path, text, fmt, focal, cx, cy, doffs, baseline, metres):
    c = read_calibration(sample_scene.write_text(tmp_path / "calib.txt", text))
    assert (c.format, c.focal, c.cx, c.cy, c.doffs, c.metres_per_unit) == (fmt, focal, cx, cy, doffs, metres)
    assert c.baseline == pytest.approx(baseline, abs=1e-12)


@pytest.mark.parametrize("with_projections", [True, False], ids=["P1 P2", "Q only"])
def test_opencv_extrinsics_give_stereo_rectifys_q(tmp_path, with_projections):
    m1 = np.array([[700.0, 0, 318], [0, 702, 241], [0, 0, 1]])
    m2 = np.array([[705.0, 0, 325], [0, 703, 236], [0, 0, 1]])
    # Without CALIB_ZERO_DISPARITY the rectified principal points differ: doffs != 0.
    intrinsics, extrinsics, q = sample_scene.write_opencv_files(tmp_path, with_projections, m1, m2, (640, 480))
    c = load_calibration("", intrinsics, extrinsics, "mm")
    assert c.format == "opencv" and c.metres_per_unit == 1e-3
    assert c.baseline == pytest.approx(sample_scene.BASELINE_MM, abs=1e-9) and abs(c.doffs) > 1.0
    assert np.abs(reprojection_matrix(c) - q).max() < 1e-9
    # --calib=extrinsics.yml reads the same file alone; its unit is unknown.
    alone = read_calibration(extrinsics)
    assert alone.focal == c.focal and alone.metres_per_unit == 0.0


def test_opencv_rectification_is_read_back(tmp_path):
    intrinsics, extrinsics, _ = sample_scene.write_opencv_files(tmp_path)
    r = read_opencv_rectification(intrinsics, extrinsics)
    fin, fex = cv2.FileStorage(intrinsics, cv2.FILE_STORAGE_READ), cv2.FileStorage(extrinsics, cv2.FILE_STORAGE_READ)
    for value, fs, key in ((r.m1, fin, "M1"), (r.d1, fin, "D1"), (r.m2, fin, "M2"), (r.d2, fin, "D2"),
                           (r.r1, fex, "R1"), (r.r2, fex, "R2"), (r.p1, fex, "P1"), (r.p2, fex, "P2")):
        assert value.dtype == np.float64 and np.array_equal(value, fs.getNode(key).mat()), key


SWAPPED = KITTI_P0 + "P2:" + KITTI_P3[3:] + "P3:" + KITTI_P2[3:]


@pytest.mark.parametrize("text,parts", [
    (KITTI_P0 + KITTI_P2, ["key P3", "missing", "12 numbers"]),
    ("P2: 1 0 0 0 0 1 0 0 0 0 1\n" + KITTI_P3, ["line 1 (P2)", "has 11 numbers", "12 numbers"]),
    (KITTI_P0 + KITTI_P2 + "P3: 1 x\n", ["line 3 (P3)", "'x' is not a finite number"]),
    (KITTI_P0 + KITTI_P2 + "P3: 1 inf 0 0 0 1 0 0 0 0 1 0\n", ["line 3 (P3)", "'inf' is not a finite number"]),
    (KITTI_ODOMETRY + KITTI_P3, ["line 4", "the key P3 is given again (first on line 3)"]),
    (SWAPPED, ["keys P2/P3", "not to the right"]),
    (KITTI_P0 + KITTI_P2 + KITTI_P3.replace("7.188560000000e+02", "7.2e+02", 1), ["differ in focal length"]),
    (MIDDLEBURY.replace("baseline=176.252", "baseline=-1"), ["key baseline", "positive number of millimetres"]),
    (MIDDLEBURY.replace("doffs=209.059\n", ""), ["key doffs", "missing"]),
    ("cam0=[1 0 2; 0 1 3]\n", ["line 1 (cam0)", "has 6 numbers", "3x3 camera matrix"]),
    ("focal: 3\n", ["unknown calibration format"]),
], ids=["no P3", "short P2", "a word", "inf", "twice", "swapped", "focal", "baseline", "no doffs", "cam0 2x3",
        "unknown"])
def test_broken_text_files_name_file_line_and_expectation(tmp_path, text, parts):
    path = sample_scene.write_text(tmp_path / "calib.txt", text)
    msg = error_of(read_calibration, path)
    assert msg.startswith(path + ": ") or msg.startswith(path + ", "), msg
    for part in parts:
        assert part in msg, msg


def test_missing_and_binary_files(tmp_path):
    assert "cannot open the calibration file" in error_of(read_calibration, str(tmp_path / "missing.txt"))
    assert "cannot open the OpenCV calibration file" in error_of(read_calibration, str(tmp_path / "missing.yml"))
    left = str(tmp_path / "left.png")
    cv2.imwrite(left, sample_scene.scene_pair()[0])
    assert "unknown calibration format" in error_of(read_calibration, left)


def test_broken_opencv_files_and_flags(tmp_path):
    intrinsics, extrinsics, _ = sample_scene.write_opencv_files(tmp_path)
    # -i and -e swapped: the intrinsics have no P1/P2/Q, the extrinsics no M1/M2.
    assert "neither P1 and P2 nor Q" in error_of(load_calibration, "", extrinsics, intrinsics, "")
    msg = error_of(read_opencv_rectification, extrinsics, intrinsics)
    assert "key M1" in msg and "intrinsics file" in msg and extrinsics in msg
    bad_d = sample_scene.write_storage(tmp_path / "bad_d.yml", {"M1": np.eye(3), "D1": np.zeros((2, 3)),
                                                                "M2": np.eye(3), "D2": np.zeros((1, 5))})
    msg = error_of(read_opencv_rectification, bad_d, extrinsics)
    assert "key D1" in msg and "distortion coefficients" in msg
    msg = error_of(read_calibration, sample_scene.write_storage(tmp_path / "bad_q.yml", {"Q": np.eye(3)}))
    assert "key Q" in msg and "is 3x3x1" in msg and "4x4" in msg
    msg = error_of(read_calibration, sample_scene.write_storage(tmp_path / "nan_q.yml", {"Q": np.full((4, 4), np.nan)}))
    assert "key Q" in msg and "non-finite" in msg
    msg = error_of(read_calibration, sample_scene.write_storage(tmp_path / "left_q.yml", {"Q": -np.eye(4)}))
    assert "key Q" in msg and "left-right pair" in msg
    broken = sample_scene.write_text(tmp_path / "broken.yml", "%YAML:1.0\nQ: [1, 2\n")
    assert error_of(read_calibration, broken).startswith(broken + ": not a valid OpenCV file")

    assert "not both" in error_of(load_calibration, extrinsics, "", extrinsics, "")
    assert "needs -e" in error_of(load_calibration, "", intrinsics, "", "")
    msg = error_of(load_calibration, "", intrinsics, str(tmp_path / "x.txt"), "")
    assert "expected an OpenCV extrinsics file" in msg
    assert "expected m, cm or mm" in error_of(load_calibration, extrinsics, "", "", "inch")
    assert load_calibration(extrinsics, "", "", "cm").metres_per_unit == 1e-2
