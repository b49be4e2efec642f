# SPDX-License-Identifier: Apache-2.0
"""The safetensors layout of docs/weights-format.md: write the library's weights file (and the
golden parity files), read them back. Plain struct + json; no extra package needed."""

import json
import struct

import numpy as np

_DTYPES = {"F32": "<f4", "F16": "<f2", "U8": "u1", "I32": "<i4"}
_NAMES = {np.dtype("<f4"): "F32", np.dtype("<f2"): "F16", np.dtype("u1"): "U8",
          np.dtype("<i4"): "I32"}


def write(path, tensors, metadata):
    """tensors: {name: np.ndarray of float32/float16/uint8/int32}; metadata: {str: str}."""
    header, blobs, off = {}, [], 0
    for name, a in tensors.items():
        a = np.ascontiguousarray(a)
        dt = a.dtype.newbyteorder("<") if a.dtype.byteorder == ">" else a.dtype
        b = a.astype(dt).tobytes()
        header[name] = {"dtype": _NAMES[np.dtype(dt)], "shape": list(a.shape),
                        "data_offsets": [off, off + len(b)]}
        blobs.append(b)
        off += len(b)
    header["__metadata__"] = {str(k): str(v) for k, v in metadata.items()}
    h = json.dumps(header, sort_keys=True).encode()
    h += b" " * (-len(h) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)) + h + b"".join(blobs))


def read(path):
    """-> ({name: np.ndarray}, metadata)"""
    with open(path, "rb") as f:
        data = f.read()
    (n,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8:8 + n])
    meta = header.pop("__metadata__", {})
    base = 8 + n
    out = {}
    for name, e in header.items():
        b, end = e["data_offsets"]
        out[name] = np.frombuffer(data[base + b:base + end], dtype=_DTYPES[e["dtype"]]).reshape(
            e["shape"]).copy()
    return out, meta


def fmt(v):
    """A float as the shortest string that parses back to the same float32 value."""
    return np.format_float_positional(np.float32(v), unique=True, trim="-")
