# SPDX-License-Identifier: Apache-2.0
"""samples/python/stereo_dt_match.py's video flags (--video, two image sequences, --max-frames,
per-frame output patterns) on the synthetic plane of sample_scene: a side-by-side MJPG video and
an image sequence in, depth PNGs and PLY point clouds out, the same files as the C++ sample's, and
its error exits (as tests/sample/test_sample_end_to_end.cpp for C++)."""
import cv2
import numpy as np
import pytest

import sample_scene
from conftest import py_sample, run_sample
from frame_source import format_frame_path, is_frame_pattern
from sample_error import SampleError
from sample_scene import RANGE


@pytest.mark.parametrize("pattern,index,expected", [
    ("left_%06d.png", 7, "left_000007.png"), ("%d.png", 12, "12.png"), ("a%%b_%03i.ply", 5, "a%b_005.ply"),
    ("x_%-3u_.png", 4, "x_4  _.png")])
def test_frame_patterns(pattern, index, expected):
    assert is_frame_pattern(pattern) and format_frame_path(pattern, index) == expected


@pytest.mark.parametrize("pattern,message", [
    ("depth.png", "is not a frame pattern"), ("100%%.png", "is not a frame pattern"),
    ("a_%d_%d.png", "exactly one %d"), ("a_%s.png", "only integer conversions"), ("a_%", "only integer conversions")])
def test_not_frame_patterns(pattern, message):
    assert not is_frame_pattern(pattern)
    with pytest.raises(SampleError, match=message):
        format_frame_path(pattern, 0)


def test_side_by_side_video_gives_depth_and_point_cloud_per_frame(tmp_path):
    writer = cv2.VideoWriter(str(tmp_path / "sbs.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10,
                             (2 * sample_scene.VIEW_W, sample_scene.VIEW_H))
    assert writer.isOpened()
    for i in range(3):
        writer.write(np.hstack(sample_scene.scene_pair(i)))
    writer.release()
    calib = sample_scene.write_text(tmp_path / "calib.txt", sample_scene.MIDDLEBURY)
    rc, out, err = run_sample(py_sample(f"--video={tmp_path / 'sbs.avi'}", RANGE, f"--calib={calib}",
                                        f"--depth={tmp_path / 'depth_%03d.png'}",
                                        f"--pointcloud={tmp_path / 'cloud_%03d.ply'}",
                                        f"--disparity={tmp_path / 'disp_%03d.png'}"))
    assert rc == 0, out + err
    assert f"input: side-by-side video {tmp_path / 'sbs.avi'}" in out
    assert "frames: 3; first frame compute():" in out and "fps; whole loop" in out, out
    for i in range(3):
        assert (tmp_path / f"disp_{i:03d}.png").exists()
        # MJPG-compressed texture: most of the plane within 2 % (0.16 px of disparity).
        assert sample_scene.plane_share(tmp_path / f"depth_{i:03d}.png", tmp_path / f"cloud_{i:03d}.ply") > 0.8, i
    assert not (tmp_path / "depth_003.png").exists()


def write_sequence(folder, count, first):
    for i in range(count):
        left, right = sample_scene.scene_pair(i)
        assert cv2.imwrite(str(folder / f"left_{first + i:02d}.png"), left)
        assert cv2.imwrite(str(folder / f"right_{first + i:02d}.png"), right)
    return str(folder / "left_%02d.png"), str(folder / "right_%02d.png")


def test_image_sequences_from_one_and_max_frames_give_the_cpp_samples_files(cpp_sample, tmp_path):
    left, right = write_sequence(tmp_path, 3, first=1)  # no frame 0: numbered from 1
    calib = sample_scene.write_text(tmp_path / "calib.txt", sample_scene.MIDDLEBURY)
    for name, command in (("cpp", [cpp_sample]), ("py", py_sample())):
        rc, out, err = run_sample(command + [left, right, RANGE, "--max-frames=2", f"--calib={calib}",
                                             f"--depth={tmp_path / (name + '_depth_%d.png')}",
                                             f"--pointcloud={tmp_path / (name + '_cloud_%d.ply')}"])
        assert rc == 0, out + err
        assert "frames: 2;" in out and f"input: image sequences {left} and {right}" in out, out
        assert not (tmp_path / f"{name}_depth_2.png").exists()
    for i in range(2):  # outputs numbered from 0
        depth, cloud = tmp_path / f"py_depth_{i}.png", tmp_path / f"py_cloud_{i}.ply"
        assert sample_scene.plane_share(depth, cloud) > 0.9, i
        expected = cv2.imread(str(tmp_path / f"cpp_depth_{i}.png"), cv2.IMREAD_UNCHANGED)
        assert np.array_equal(cv2.imread(str(depth), cv2.IMREAD_UNCHANGED), expected), i
        _, got = sample_scene.read_ply(str(cloud))
        _, want = sample_scene.read_ply(str(tmp_path / f"cpp_cloud_{i}.ply"))
        assert len(got) == len(want)
        for key in ("x", "y", "z"):
            np.testing.assert_allclose(got[key], want[key], rtol=1e-6, atol=1e-7, err_msg=f"frame {i} {key}")


def test_errors_exit_with_1_and_a_message(tmp_path):
    calib = sample_scene.write_text(tmp_path / "calib.txt", sample_scene.MIDDLEBURY)
    for i in range(2):
        left, right = sample_scene.scene_pair(i)
        assert cv2.imwrite(str(tmp_path / f"l_{i}.png"), left)
        if i == 0:
            assert cv2.imwrite(str(tmp_path / f"r_{i}.png"), right)
        assert cv2.imwrite(str(tmp_path / f"odd_{i}.png"), left[:, :95])
    seq = [str(tmp_path / "l_%d.png"), str(tmp_path / "r_%d.png"), RANGE]
    odd = f"--video={tmp_path / 'odd_%d.png'}"
    cases = [
        (seq, "the sequences differ in length"),
        ([odd, RANGE], "must have an even width"),
        ([f"--video={tmp_path / 'missing.avi'}"], "no such file"),
        ([f"--video={calib}"], "not an image or video OpenCV can decode"),
        (seq + [f"--calib={calib}", f"--depth={tmp_path / 'depth.png'}"], "is not a frame pattern"),
        (seq + [f"--depth={tmp_path / 'depth_%d.png'}"], "need the calibration"),
        (seq + [f"--calib={tmp_path / 'l_0.png'}"], "unknown calibration format"),
        ([odd] + seq, "not both"),
        (seq + ["--max-frames=-1"], "--max-frames must be 0 (all) or positive, not -1"),
        (seq + ["--gt=gt.png"], "--gt is for a still pair"),
        ([str(tmp_path / "l_%d.png"), str(tmp_path / "l_0.png")], "must both be patterns"),
        (seq + ["--max-frames=two"], "invalid int value: 'two'"),
    ]
    for args, message in cases:
        rc, out, err = run_sample(py_sample(*args))
        assert rc == 1 and "error: " in err and message in err and "Traceback" not in err, f"{args}\n{out}{err}"
