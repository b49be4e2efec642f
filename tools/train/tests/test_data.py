# SPDX-License-Identifier: Apache-2.0
"""Dataset layouts and the split rule of the trainer."""
import os

import numpy as np
import pytest
from PIL import Image

import train
from conftest import DATA
from opencv_dt_train import data as ds


def test_kitti_layout_is_read(tmp_path):
    for sub in ("image_2", "image_3", "disp_occ_0"):
        os.makedirs(tmp_path / sub)
    rgb = np.random.default_rng(0).integers(0, 256, (6, 9, 3), dtype=np.uint8)
    for sub in ("image_2", "image_3"):
        Image.fromarray(rgb).save(tmp_path / sub / "000007_10.png")
        Image.fromarray(rgb).save(tmp_path / sub / "000007_11.png")  # not a GT frame: ignored
    gt = np.zeros((6, 9), np.uint16)
    gt[2, 3] = 256 * 12 + 128                                  # 12.5 px
    Image.fromarray(gt).save(tmp_path / "disp_occ_0" / "000007_10.png")
    scenes = ds.load_scenes(str(tmp_path))
    assert [s.name for s in scenes] == ["kitti2015/000007_10"]
    v = ds.load_views(scenes[0])[0]
    assert v.left.shape == (6, 9, 3) and np.array_equal(v.left, rgb[:, :, ::-1])  # BGR, as OpenCV
    assert v.gt[2, 3] == 12.5 and v.gt.sum() == 12.5


def test_index_layout_gray_and_mirrored_views():
    s = ds.select(ds.load_index(DATA), "middlebury2001/map")[0]
    views = ds.load_views(s)
    assert [v.name for v in views] == ["middlebury2001/map", "middlebury2001/map#mirrored"]
    assert views[0].left.ndim == 2                              # gray scene stays 8UC1
    right = ds.read_image(s.right, 1)
    assert np.array_equal(views[1].left, right[:, ::-1])        # (flip(R), flip(L))


def test_a_scene_in_both_splits_is_refused():
    args = train.parse_args(["--data", DATA, "--out", "/tmp/unused", "--train",
                             "middlebury2001/venus,middlebury2001/bull", "--val", "middlebury2001/venus"])
    with pytest.raises(SystemExit, match="both the training and the validation"):
        train.Trainer(args).load_data()


def test_unknown_scene_is_refused():
    with pytest.raises(ValueError, match="unknown scenes"):
        ds.select(ds.load_index(DATA), "middlebury2001/nonexistent")
