# SPDX-License-Identifier: Apache-2.0
"""Stereo datasets for training: the index.json layout of data/ (and ../shared/data/stereo) and
the KITTI 2015 training layout. Images are held as OpenCV holds them (uint8, HxWx3 in BGR order,
or HxW for gray scenes) so that every stage sees exactly what the C++ library sees."""

import json
import os
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np
from PIL import Image


@dataclass
class Scene:
    dataset: str
    scene: str
    left: str
    right: str
    gt: Optional[str]
    gt_right: Optional[str]
    gt_format: str
    gt_scale: float
    ndisp: int
    channels: int = 3
    extra: dict = field(default_factory=dict)

    @property
    def name(self):
        return f"{self.dataset}/{self.scene}"


def read_image(path, channels):
    """uint8 image as OpenCV's imread would give it: BGR (HxWx3) or gray (HxW)."""
    img = Image.open(path)
    if channels == 1:
        if img.mode not in ("L", "P"):
            # OpenCV's IMREAD_GRAYSCALE on colour files uses BT.601; the bundled gray scenes are
            # stored gray, so this branch only guards odd inputs.
            img = img.convert("L")
        return np.asarray(img.convert("L"), dtype=np.uint8).copy()
    rgb = np.asarray(img.convert("RGB"), dtype=np.uint8)
    return np.ascontiguousarray(rgb[:, :, ::-1])


def read_pfm(path):
    """float32 HxW, top row first (PFM stores rows bottom-up; colour PFM keeps channel 0)."""
    with open(path, "rb") as f:
        magic = f.readline().strip()
        dims = f.readline().split()
        while len(dims) < 2:
            dims += f.readline().split()
        w, h = int(dims[0]), int(dims[1])
        scale = float(f.readline().strip())
        cn = 3 if magic == b"PF" else 1
        data = np.frombuffer(f.read(w * h * cn * 4), dtype=">f4" if scale > 0 else "<f4")
    return np.flipud(data.reshape(h, w, cn)[:, :, 0]).astype(np.float32)


def read_disparity(path, fmt, scale):
    """GT disparity in pixels, float32; 0 or non-finite = no GT."""
    if fmt == "pfm":
        d = read_pfm(path)
    else:
        d = np.asarray(Image.open(path), dtype=np.float32) / float(scale)
        if d.ndim == 3:
            d = d[:, :, 0]
    d = d.astype(np.float32)
    d[~np.isfinite(d)] = 0.0
    return d


def load_index(folder) -> List[Scene]:
    with open(os.path.join(folder, "index.json")) as f:
        entries = json.load(f)
    scenes = []
    for e in entries:
        def p(k):
            return os.path.join(folder, e[k]) if e.get(k) else None
        scenes.append(Scene(e["dataset"], e["scene"], p("left"), p("right"), p("gt"),
                            p("gt_right"), e["gt_format"], float(e["gt_scale"]),
                            int(e["ndisp_suggested"]), int(e.get("channels", 3)) if
                            int(e.get("channels", 3)) == 1 else 3, e))
    return scenes


def load_kitti(folder, ndisp=192) -> List[Scene]:
    """KITTI 2015 training folder: image_2/image_3/disp_occ_0 (16-bit PNG / 256)."""
    gt_dir = os.path.join(folder, "disp_occ_0")
    scenes = []
    for name in sorted(os.listdir(gt_dir)):
        if not name.endswith("_10.png"):
            continue
        scenes.append(Scene("kitti2015", name[:-4], os.path.join(folder, "image_2", name),
                            os.path.join(folder, "image_3", name), os.path.join(gt_dir, name),
                            None, "png", 256.0, ndisp))
    return scenes


def load_scenes(folder) -> List[Scene]:
    if os.path.exists(os.path.join(folder, "index.json")):
        return load_index(folder)
    if os.path.isdir(os.path.join(folder, "disp_occ_0")):
        return load_kitti(folder)
    raise ValueError(f"{folder}: neither an index.json folder nor a KITTI training folder")


def select(scenes, names):
    """Scenes whose 'dataset/scene' or 'dataset' is in names (comma-separated string or list)."""
    if isinstance(names, str):
        names = [n for n in names.split(",") if n]
    want = set(names)
    out = [s for s in scenes if s.name in want or s.dataset in want]
    missing = want - {s.name for s in out} - {s.dataset for s in out}
    if missing:
        raise ValueError(f"unknown scenes: {sorted(missing)}")
    return out


def downscale(img, factor):
    """Box downscaling by an integer factor (images); used to bring 960x540 Scene Flow pairs to a
    size and disparity range that trains on a CPU."""
    if factor == 1:
        return img
    h, w = img.shape[:2]
    h2, w2 = h // factor, w // factor
    x = img[:h2 * factor, :w2 * factor].astype(np.float32)
    x = x.reshape(h2, factor, w2, factor, *img.shape[2:]).mean(axis=(1, 3))
    return np.clip(np.rint(x), 0, 255).astype(np.uint8)


def downscale_disparity(d, factor):
    """Nearest (top-left) sample of each block, divided by the factor; keeps 'no GT' exact."""
    if factor == 1:
        return d
    return (d[::factor, ::factor][: d.shape[0] // factor, : d.shape[1] // factor] /
            float(factor)).astype(np.float32)


@dataclass
class View:
    """One reference view ready for training: left (reference) and right images, GT of the
    reference, the disparity range; `mirrored` views are (flip(R), flip(L), flip(GT_right))."""
    name: str
    left: np.ndarray
    right: np.ndarray
    gt: np.ndarray
    ndisp: int


def load_views(scene: Scene, factor=1, mirrored=True) -> List[View]:
    left = downscale(read_image(scene.left, scene.channels), factor)
    right = downscale(read_image(scene.right, scene.channels), factor)
    nd = int(np.ceil(scene.ndisp / factor))
    views = []
    if scene.gt:
        gt = downscale_disparity(read_disparity(scene.gt, scene.gt_format, scene.gt_scale), factor)
        views.append(View(scene.name, left, right, gt, nd))
    if mirrored and scene.gt_right:
        gtr = downscale_disparity(read_disparity(scene.gt_right, scene.gt_format, scene.gt_scale),
                                  factor)
        views.append(View(scene.name + "#mirrored", np.ascontiguousarray(right[:, ::-1]),
                          np.ascontiguousarray(left[:, ::-1]), np.ascontiguousarray(gtr[:, ::-1]),
                          nd))
    return views
