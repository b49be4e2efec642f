# SPDX-License-Identifier: Apache-2.0
"""What the tests of the Python sample's 3D and video flags share: a synthetic scene of known
geometry, its calibration in every format the sample reads, a PLY reader written from the format's
definition (independent of the writers under test).

The scene is a textured fronto-parallel plane at 1 m: 8 px of disparity through a 100 px focal
length and an 80 mm baseline (as in tests/sample/test_sample_end_to_end.cpp).
"""
import cv2
import numpy as np

VIEW_W, VIEW_H, DISPARITY = 96, 64, 8
FOCAL, CX, CY, BASELINE_MM = 100.0, 47.5, 31.5, 80.0
PLANE_MM = FOCAL * BASELINE_MM / DISPARITY  # 1000
# One size and range for every run, so that PoCL builds the OpenCL programs once.
RANGE = "--max-disparity=16"

MIDDLEBURY = (f"cam0=[{FOCAL} 0 {CX}; 0 {FOCAL} {CY}; 0 0 1]\ncam1=[{FOCAL} 0 {CX}; 0 {FOCAL} {CY}; 0 0 1]\n"
              f"doffs=0\nbaseline={BASELINE_MM}\n")


def kitti_projection(tx_pixels):
    """A KITTI P line's 12 numbers: K [I | t], P(0,3) = f * tx."""
    return f"{FOCAL} 0 {CX} {tx_pixels} 0 {FOCAL} {CY} 0 0 0 1 0"


def scene_pair(frame=0):
    """Frame `frame` of the scene (a different texture per frame), left and right BGR views,
    smoothed so that MJPG keeps the texture."""
    rng = np.random.default_rng(1000 + frame)
    big = rng.integers(0, 256, (VIEW_H, VIEW_W + DISPARITY, 3), dtype=np.uint8)
    left, right = big[:, :VIEW_W], big[:, DISPARITY:DISPARITY + VIEW_W]
    return cv2.GaussianBlur(left, (0, 0), 1.0), cv2.GaussianBlur(right, (0, 0), 1.0)


def write_still_pair(folder):
    """Frame 0 as left.png and right.png; returns the two paths."""
    left, right = scene_pair(0)
    paths = [str(folder / "left.png"), str(folder / "right.png")]
    assert cv2.imwrite(paths[0], left) and cv2.imwrite(paths[1], right)
    return paths


def write_text(path, text):
    path.write_text(text, encoding="utf-8")
    return str(path)


def write_opencv_files(folder, with_projections=True, m1=None, m2=None, size=(VIEW_W, VIEW_H), flags=0,
                       d=None, rotation=None):
    """intrinsics.yml and extrinsics.yml as OpenCV's stereo_calib sample writes them, for the
    scene's rig (no distortion nor rotation) unless given other cameras, distortion or rotation;
    returns the two paths and Q."""
    m1 = np.array([[FOCAL, 0, CX], [0, FOCAL, CY], [0, 0, 1]]) if m1 is None else m1
    m2 = m1 if m2 is None else m2
    d = np.zeros((1, 5)) if d is None else d
    rotation = np.eye(3) if rotation is None else rotation
    t = np.array([[-BASELINE_MM], [0.0], [0.0]])
    r1, r2, p1, p2, q, _, _ = cv2.stereoRectify(m1, d, m2, d, size, rotation, t, flags=flags, alpha=-1)
    intrinsics = write_storage(folder / "intrinsics.yml", {"M1": m1, "D1": d, "M2": m2, "D2": d})
    ex = {"R": rotation, "T": t, "R1": r1, "R2": r2, **({"P1": p1, "P2": p2} if with_projections else {}), "Q": q}
    return intrinsics, write_storage(folder / "extrinsics.yml", ex), q


def write_storage(path, matrices):
    """An OpenCV FileStorage file of the matrices {key: array}; returns its path."""
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for key, m in matrices.items():
        fs.write(key, m)
    fs.release()
    return str(path)


PLY_TYPES = {"float": "<f4", "float32": "<f4", "uchar": "u1", "uint8": "u1", "int": "<i4", "double": "<f8"}


def read_ply(path):
    """(header lines, vertices as a structured array) of a binary little-endian PLY whose only
    non-empty element is `vertex` with scalar properties; asserts the file holds nothing else."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[0] == "ply" and header[1] == "format binary_little_endian 1.0", header
    count, fields, element = 0, [], None
    for line in header:
        words = line.split()
        if words[0] == "element":
            element = words[1]
            if element == "vertex":
                count = int(words[2])
            else:
                assert int(words[2]) == 0, f"{path}: element {words[1]} is not empty"
        elif words[0] == "property" and element == "vertex":
            fields.append((words[2], PLY_TYPES[words[1]]))
    vertices = np.frombuffer(data, np.dtype(fields), count=count, offset=end)
    assert end + vertices.nbytes == len(data), f"{path}: {len(data) - end - vertices.nbytes} bytes after the vertices"
    return header, vertices


def plane_share(depth_path, ply_path):
    """Share of the pixels whose depth is within 2 % of the plane's; checks that the PLY beside
    the depth holds one vertex per pixel with a depth, at that depth (its z in metres)."""
    depth = cv2.imread(str(depth_path), cv2.IMREAD_UNCHANGED)
    assert depth is not None and depth.dtype == np.uint16 and depth.shape == (VIEW_H, VIEW_W), depth_path
    _, vertices = read_ply(str(ply_path))
    assert len(vertices) == np.count_nonzero(depth), ply_path
    # Row order, pixels with a depth only: each vertex's z is its pixel's depth, to the mm.
    assert np.abs(vertices["z"] * 1000.0 - depth[depth > 0]).max() <= 0.5
    return np.count_nonzero(np.abs(depth.astype(np.float64) - PLANE_MM) <= 0.02 * PLANE_MM) / depth.size
