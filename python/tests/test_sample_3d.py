# SPDX-License-Identifier: Apache-2.0
"""samples/python/stereo_dt_match.py's 3D flags (--calib, -i/-e, --calib-unit, --depth,
--pointcloud): the geometry of samples/python/stereo_geometry.py on known disparities, the plane of
the synthetic scene through every calibration format, and the same depth and point cloud as the
C++ sample's on the same pair."""
import os

import cv2
import numpy as np
import pytest

import sample_scene
from conftest import DATA, pair_by_scene, py_sample, run_sample
from sample_scene import CX, CY, FOCAL, RANGE
from sample_error import SampleError
from stereo_calibration import StereoCalibration
from stereo_geometry import depth_millimetres, reproject_disparity, write_point_cloud


def test_reprojection_follows_the_formula_and_leaves_out_what_has_no_point():
    calib = StereoCalibration(focal=100.0, cx=1.5, cy=0.5, doffs=-2.0, baseline=80.0, metres_per_unit=1e-3)
    # Z = f B / (d + doffs) = 8 m / (d - 2): 2.0 is at infinity, 1.5 beyond it; NaN and inf are
    # not disparities.
    disparity = np.array([[10.0, 4.0, 2.0, 1.5], [np.nan, np.inf, 2.4, 42.0]], np.float32)
    z = {(0, 0): 1.0, (0, 1): 4.0, (1, 2): 20.0, (1, 3): 0.2}
    for min_disparity, kept in ((0, z), (3, {k: v for k, v in z.items() if k != (1, 2)})):
        # With a smallest disparity of 3, 2.4 (and the matcher's "none", 2) has no disparity.
        points = reproject_disparity(disparity, calib, min_disparity)
        valid = np.isfinite(points[:, :, 2])
        assert {tuple(i) for i in np.argwhere(valid)} == set(kept), min_disparity
        for (y, x), depth in kept.items():
            np.testing.assert_allclose(points[y, x], [(x - 1.5) * depth / 100, (y - 0.5) * depth / 100, depth],
                                       rtol=1e-6)
        assert np.isnan(points[~valid]).all()
    depth = depth_millimetres(reproject_disparity(disparity, calib, 0))
    assert depth.dtype == np.uint16
    assert depth.tolist() == [[1000, 4000, 0, 0], [0, 0, 20000, 200]]


def test_depth_rounds_to_the_millimetre_and_clips_at_65535():
    points = np.full((1, 4, 3), np.nan, np.float32)
    points[0, :, 2] = [0.0014, 0.0016, 70.0, -1.0]
    assert depth_millimetres(points).tolist() == [[1, 2, 65535, 0]]


def test_no_unit_and_bad_point_cloud_paths_are_errors(tmp_path):
    disparity = np.full((2, 2), 5.0, np.float32)
    with pytest.raises(SampleError, match="--calib-unit"):
        reproject_disparity(disparity, StereoCalibration(focal=1, baseline=1), 0)
    points = reproject_disparity(disparity, StereoCalibration(focal=1, baseline=1, metres_per_unit=1), 0)
    image = np.zeros((2, 2, 3), np.uint8)
    with pytest.raises(SampleError, match="must end in .ply"):
        write_point_cloud(str(tmp_path / "cloud.txt"), points, image)
    with pytest.raises(SampleError, match="cannot write"):
        write_point_cloud(str(tmp_path / "missing" / "cloud.ply"), points, image)
    with pytest.raises(SampleError, match="8-bit image of the disparity's size"):
        write_point_cloud(str(tmp_path / "cloud.ply"), points, np.zeros((3, 2, 3), np.uint8))


def calibration_flags(folder, fmt):
    """The sample's flags for the scene's calibration in the format `fmt`."""
    if fmt == "middlebury2014":
        return [f"--calib={sample_scene.write_text(folder / 'calib.txt', sample_scene.MIDDLEBURY)}"]
    if fmt in ("kitti", "kitti-raw"):
        keys = ("P2", "P3") if fmt == "kitti" else ("P_rect_02", "P_rect_03")
        tx = -FOCAL * sample_scene.BASELINE_MM / 1000  # metres
        text = f"{keys[0]}: {sample_scene.kitti_projection(0)}\n{keys[1]}: {sample_scene.kitti_projection(tx)}\n"
        return [f"--calib={sample_scene.write_text(folder / 'calib.txt', text)}"]
    # The scene's rig in OpenCV's stereo_calib files, rectified with CALIB_ZERO_DISPARITY: the
    # rectified views are the pair itself.
    intrinsics, extrinsics, _ = sample_scene.write_opencv_files(folder, flags=cv2.CALIB_ZERO_DISPARITY)
    rectify = [f"-i={intrinsics}"] if fmt == "opencv -i -e" else []
    return rectify + [f"-e={extrinsics}", "--calib-unit=mm"]


@pytest.mark.parametrize("fmt", ["middlebury2014", "kitti", "kitti-raw", "opencv -e", "opencv -i -e"])
def test_each_calibration_format_puts_the_plane_at_its_depth(tmp_path, fmt):
    left, right = sample_scene.write_still_pair(tmp_path)
    depth, cloud = tmp_path / "depth.png", tmp_path / "cloud.ply"
    rc, out, err = run_sample(py_sample(left, right, RANGE, *calibration_flags(tmp_path, fmt),
                                        f"--depth={depth}", f"--pointcloud={cloud}"))
    assert rc == 0, out + err
    assert f"calibration: {fmt.split()[0]}, focal 100.00 px, principal point (47.50, 31.50)" in out
    assert ("rectifying the views" in out) == (fmt == "opencv -i -e")
    assert sample_scene.plane_share(depth, cloud) > 0.9
    n = np.count_nonzero(cv2.imread(str(depth), cv2.IMREAD_UNCHANGED))
    assert f"3D: {n} points of {sample_scene.VIEW_W * sample_scene.VIEW_H} pixels" in out
    # Each vertex has the colour of its pixel of the left image, as RGB.
    _, vertices = sample_scene.read_ply(str(cloud))
    valid = cv2.imread(str(depth), cv2.IMREAD_UNCHANGED) > 0
    bgr = cv2.imread(left)[valid]
    assert np.array_equal(np.stack([vertices["red"], vertices["green"], vertices["blue"]], 1), bgr[:, ::-1])


def test_opencv_files_need_their_unit(tmp_path):
    left, right = sample_scene.write_still_pair(tmp_path)
    _, extrinsics, _ = sample_scene.write_opencv_files(tmp_path)
    rc, out, err = run_sample(py_sample(left, right, RANGE, f"-e={extrinsics}", f"--depth={tmp_path / 'd.png'}"))
    assert rc == 1 and "error: the calibration's length unit is unknown" in err and "--calib-unit" in err, out + err
    assert "Traceback" not in err


def test_same_depth_and_point_cloud_as_the_cpp_sample(cpp_sample, tmp_path):
    """On a real pair with a calibration whose doffs drops the smallest disparities (d + doffs <= 0)
    and --min-disparity leaving the first columns without one, so that points are left out."""
    pair = pair_by_scene("tsukuba")
    calib = sample_scene.write_text(tmp_path / "calib.txt", sample_scene.MIDDLEBURY.replace("doffs=0", "doffs=-5"))
    args = [os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]), RANGE, "--min-disparity=2",
            "--no-lr", f"--calib={calib}"]
    outputs = {}
    for name, command in (("cpp", [cpp_sample]), ("py", py_sample())):
        files = {key: str(tmp_path / f"{name}_{key}") for key in ("depth.png", "cloud.ply", "disparity.pfm")}
        rc, out, err = run_sample(command + args + [f"--depth={files['depth.png']}",
                                                    f"--pointcloud={files['cloud.ply']}",
                                                    f"--disparity={files['disparity.pfm']}"])
        assert rc == 0, out + err
        outputs[name] = files
    disparity = cv2.imread(outputs["py"]["disparity.pfm"], cv2.IMREAD_UNCHANGED)
    assert np.array_equal(disparity, cv2.imread(outputs["cpp"]["disparity.pfm"], cv2.IMREAD_UNCHANGED))
    depth = cv2.imread(outputs["py"]["depth.png"], cv2.IMREAD_UNCHANGED)
    assert np.array_equal(depth, cv2.imread(outputs["cpp"]["depth.png"], cv2.IMREAD_UNCHANGED))
    _, py_vertices = sample_scene.read_ply(outputs["py"]["cloud.ply"])
    _, cpp_vertices = sample_scene.read_ply(outputs["cpp"]["cloud.ply"])
    assert len(py_vertices) == len(cpp_vertices) == np.count_nonzero(depth)
    assert 0.2 * depth.size < len(py_vertices) < 0.95 * depth.size  # some left out, most kept
    for key in ("x", "y", "z"):
        np.testing.assert_allclose(py_vertices[key], cpp_vertices[key], rtol=1e-6, atol=1e-7, err_msg=key)
    for key in ("red", "green", "blue"):
        assert np.array_equal(py_vertices[key], cpp_vertices[key]), key
    # The points are the formula's on the disparity written beside them (inf = none in PFM).
    known = np.isfinite(disparity) & (disparity - 5 > 0)
    ys, xs = np.nonzero(known)
    z = FOCAL * 0.08 / (disparity[known].astype(np.float64) - 5)
    for key, expected in (("x", (xs - CX) * z / FOCAL), ("y", (ys - CY) * z / FOCAL), ("z", z)):
        np.testing.assert_allclose(py_vertices[key], expected, rtol=1e-5, atol=1e-6, err_msg=key)


def test_rectification_with_distortion_and_rotation_is_the_cpp_samples(cpp_sample, tmp_path):
    """-i and -e with a distorted, rotated rig: both samples undistort and rectify the raw views
    alike, so that their disparity and depth are the same."""
    pair = pair_by_scene("tsukuba")
    rotation, _ = cv2.Rodrigues(np.array([0.0, 0.01, 0.005]))
    intrinsics, extrinsics, _ = sample_scene.write_opencv_files(
        tmp_path, m1=np.array([[300.0, 0, 190], [0, 300, 140], [0, 0, 1]]), size=(384, 288),
        d=np.array([[-0.05, 0.01, 0, 0, 0]]), rotation=rotation)
    args = [os.path.join(DATA, pair["left"]), os.path.join(DATA, pair["right"]), RANGE,
            f"-i={intrinsics}", f"-e={extrinsics}", "--calib-unit=mm"]
    files = {}
    for name, command in (("cpp", [cpp_sample]), ("py", py_sample())):
        files[name] = [str(tmp_path / f"{name}_disparity.pfm"), str(tmp_path / f"{name}_depth.png")]
        rc, out, err = run_sample(command + args + [f"--disparity={files[name][0]}", f"--depth={files[name][1]}"])
        assert rc == 0 and "rectifying the views" in out, out + err
    original = cv2.imread(os.path.join(DATA, pair["left"]), cv2.IMREAD_UNCHANGED)
    for py_file, cpp_file in zip(files["py"], files["cpp"]):
        got, expected = cv2.imread(py_file, cv2.IMREAD_UNCHANGED), cv2.imread(cpp_file, cv2.IMREAD_UNCHANGED)
        assert got.shape == original.shape[:2] and np.array_equal(got, expected), py_file
    depth = cv2.imread(files["py"][1], cv2.IMREAD_UNCHANGED)
    assert np.count_nonzero(depth) > 0.5 * depth.size
