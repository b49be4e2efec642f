#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the weights fuzzer's generated seeds into a folder: small valid files (one and two
stages, a prior model) and broken variants of them, one per rule of docs/weights-format.md's
validation (among them HED's learned upsampling, which the library refuses). The shipped models
are seeds too (tests/fuzz/README.md). Standard library only. Usage: make_seeds.py OUT_DIR"""
import json
import math
import os
import random
import struct
import sys

META = {"format": "opencv_dt.edge_cnn", "format_version": "1", "architecture": "fuzz-seed",
        "mean": "123.68,116.78,103.94", "channel_order": "RGB", "input_scale": "0.017",
        "sigma": "2.5", "alpha": "0.3", "census_window": "7"}


def tensors(widths, learned_up=False):
    rng = random.Random(len(widths) * 7 + learned_up)
    t, c = {}, 3
    for s, w in enumerate(widths, 1):
        t[f"stage{s}.conv1.weight"] = ([w, c, 3, 3], [rng.gauss(0, math.sqrt(2 / (9 * c))) for _ in range(w * c * 9)])
        t[f"stage{s}.conv1.bias"] = ([w], [rng.gauss(0.05, 0.1) for _ in range(w)])
        c = w
        t[f"side{s}.weight"] = ([8, c, 1, 1], [rng.gauss(0, 1 / math.sqrt(c)) for _ in range(8 * c)])
        t[f"side{s}.bias"] = ([8], [rng.gauss(0, 0.1) for _ in range(8)])
        if learned_up and s > 1:
            k = 2 ** s
            t[f"side{s}.up.weight"] = ([8, 8, k, k], [rng.gauss(0, 0.1) for _ in range(64 * k * k)])
    f = 8 * len(widths)
    t["fuse.weight"] = ([2, f, 1, 1], [rng.gauss(0, 1 / math.sqrt(f)) for _ in range(2 * f)])
    t["fuse.bias"] = ([2], [rng.gauss(0, 0.1) for _ in range(2)])
    return t


def parts(t, meta):
    header, data = {"__metadata__": meta}, b""
    for name in sorted(t):
        shape, values = t[name]
        raw = struct.pack("<%df" % len(values), *values)
        header[name] = {"dtype": "F32", "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        data += raw
    return header, data


def frame(text, data, pad=True):
    text = text.encode() if isinstance(text, str) else text
    if pad:
        text += b" " * (-len(text) % 8)
    return struct.pack("<Q", len(text)) + text + data


def main(out):
    os.makedirs(out, exist_ok=True)
    one, two = tensors([2]), tensors([3, 2])
    prior = dict(META, prior="classical", prior_sigma_spatial="45", prior_sigma_color="70")
    seeds = {}
    h, d = parts(one, META)
    seeds["valid_one_stage"] = frame(json.dumps(h), d)
    seeds["valid_prior"] = frame(json.dumps(parts(one, prior)[0]), d)
    h2, d2 = parts(two, META)
    seeds["valid_two_stages"] = frame(json.dumps(h2), d2)
    h2, d2 = parts(tensors([3, 2], learned_up=True), META)
    seeds["bad_learned_up"] = frame(json.dumps(h2), d2)
    text = json.dumps(h)
    seeds["bad_truncated"] = seeds["valid_one_stage"][:-5]
    seeds["bad_duplicate_key"] = frame(text.replace('"sigma": "2.5"', '"sigma": "2.5", "sigma": "9"'), d)
    seeds["bad_bom"] = frame(b"\xef\xbb\xbf" + text.encode(), d)
    seeds["bad_nul_padding"] = frame(text.encode() + b"\0" * 11, d, pad=False)
    bad = json.loads(text)
    bad["fuse.bias"]["strides"] = [1]
    seeds["bad_unknown_field"] = frame(json.dumps(bad), d)
    bad = json.loads(text)
    bad["side1.bias"]["shape"] = [2 ** 31, 512, 2 ** 31]
    seeds["bad_huge_shape"] = frame(json.dumps(bad), d)
    seeds["bad_census_window"] = frame(json.dumps(parts(one, dict(META, census_window="1e300"))[0]), d)
    seeds["bad_input_scale"] = frame(json.dumps(parts(one, dict(META, input_scale="1e38"))[0]), d)
    seeds["bad_prior_sigma"] = frame(json.dumps(parts(one, dict(prior, prior_sigma_color="1e-45"))[0]), d)
    huge = dict(one)
    huge["fuse.weight"] = (one["fuse.weight"][0], [3.4e38] + one["fuse.weight"][1][1:])
    seeds["bad_huge_weight"] = frame(json.dumps(parts(huge, META)[0]), parts(huge, META)[1])
    nan = bytearray(d)
    nan[0:4] = struct.pack("<f", float("nan"))
    seeds["bad_nan"] = frame(text, bytes(nan))
    bad = json.loads(text)
    bad["fuse.bias"]["data_offsets"] = [0, 8]
    seeds["bad_overlap"] = frame(json.dumps(bad), d)
    for name, blob in seeds.items():
        with open(os.path.join(out, name + ".safetensors"), "wb") as f:
            f.write(blob)


if __name__ == "__main__":
    main(sys.argv[1])
