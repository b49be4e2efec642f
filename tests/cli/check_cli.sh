#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Command-line hygiene of stereo_dt_match and stereo_dt_eval (issue 16): bad numbers, missing or
# unwritable output folders, directories as weights, ground truth without valid pixels, a PFM
# whose scale is not +-1, a calib.txt with a bad ndisp: each case exits non-zero with a message
# (or, for the PFM, evaluates right). Usage: check_cli.sh SAMPLE EVAL DATA_DIR
set -uo pipefail
SAMPLE=$1 EVAL=$2 DATA=$3
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
L=$DATA/middlebury2001/tsukuba/left.png R=$DATA/middlebury2001/tsukuba/right.png
failures=0

# expect_fail MESSAGE CMD...: CMD exits non-zero and its output holds MESSAGE.
expect_fail() {
  local want=$1; shift
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -eq 0 ] || [[ "$out" != *"$want"* ]]; then
    echo "FAIL (rc $rc, expected non-zero and '$want'): $*"; echo "$out" | tail -5
    failures=$((failures + 1))
  else
    echo "ok: $want"
  fi
}

# A PFM of width x height values from a Python expression over (x, y), with the given scale.
pfm() {  # path width height scale expr
  /usr/bin/python3 - "$@" <<'PY'
import struct, sys
path, w, h, scale, expr = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
big = float(scale) > 0
with open(path, "wb") as f:
    f.write(b"Pf\n%d %d\n%s\n" % (w, h, scale.encode()))
    for y in reversed(range(h)):
        f.write(struct.pack((">" if big else "<") + "%df" % w, *[eval(expr) for x in range(w)]))
PY
}

# ---- the sample ----
expect_fail "--max-disparity=64abc: expected an integer" "$SAMPLE" "$L" "$R" --max-disparity=64abc
expect_fail "--min-disparity=1.5: expected an integer" "$SAMPLE" "$L" "$R" --min-disparity=1.5
expect_fail "--gt-scale=x: expected a number" "$SAMPLE" "$L" "$R" --gt-scale=x
expect_fail "does not exist or is not writable" "$SAMPLE" "$L" "$R" --disparity="$TMP/missing/d.pfm"
expect_fail "does not exist or is not writable" "$SAMPLE" "$L" "$R" --color="$TMP/missing/c.png"
expect_fail "is a directory" "$SAMPLE" "$L" "$R" --weights="$TMP"
pfm "$TMP/zero.pfm" 384 288 -1 0
expect_fail "has no pixel with a disparity" "$SAMPLE" "$L" "$R" --max-disparity=16 --gt="$TMP/zero.pfm"
expect_fail "cannot read" "$SAMPLE" "$L" "$R" --max-disparity=16 --gt="$TMP/none.png"

# The sample's own disparity as a big-endian PFM of scale 4 (only the sign counts): bad-1 0 %.
out=$("$SAMPLE" "$L" "$R" --max-disparity=16 --disparity="$TMP/d.pfm" 2>&1) || { echo "FAIL: $out"; failures=$((failures + 1)); }
/usr/bin/python3 - "$TMP/d.pfm" "$TMP/gt.pfm" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
head, body = data.split(b"\n", 3)[:3], data.split(b"\n", 3)[3]
n = len(body) // 4
vals = struct.unpack("<%df" % n, body)
open(sys.argv[2], "wb").write(b"%s\n%s\n4.0\n" % (head[0], head[1]) + struct.pack(">%df" % n, *vals))
PY
out=$("$SAMPLE" "$L" "$R" --max-disparity=16 --gt="$TMP/gt.pfm" 2>&1)
if [[ "$out" == *"bad-1 0.00%"*"EPE 0.000 px"* ]]; then echo "ok: PFM scale 4 read by its sign"
else echo "FAIL: PFM scale 4: $out"; failures=$((failures + 1)); fi

# ---- the evaluation tool ----
expect_fail "--ndisp=-5: expected an integer in [0, 4094]" "$EVAL" "$DATA" --ndisp=-5
expect_fail "--kitti-ndisp=12x: expected an integer" "$EVAL" "$DATA" --kitti-ndisp=12x
expect_fail "does not exist or is not writable" "$EVAL" "$DATA" --csv="$TMP/missing/r.csv"
expect_fail "does not exist or is not writable" "$EVAL" "$DATA" --json="$TMP/missing/r.json"
touch "$TMP/file"
expect_fail "not a writable folder" "$EVAL" "$DATA" --out-dir="$TMP/file/sub"
# A Middlebury 2014 layout whose calib.txt says ndisp=-7.
mkdir -p "$TMP/mb/scene"
touch "$TMP/mb/scene/im0.png" "$TMP/mb/scene/im1.png" "$TMP/mb/scene/disp0GT.pfm"
printf 'cam0=[1 0 0; 0 1 0; 0 0 1]\nndisp=-7\n' > "$TMP/mb/scene/calib.txt"
expect_fail "'ndisp=-7': expected ndisp=N, a positive integer" "$EVAL" "$TMP/mb"
# An index whose ground truth has no valid pixel: an error, not a table of 0.00.
cat > "$TMP/index.json" <<JSON
[{"dataset": "t", "scene": "zero", "left": "$L", "right": "$R", "gt": "$TMP/zero.pfm",
  "gt_format": "pfm", "gt_scale": 1.0, "channels": 3, "ndisp_suggested": 16}]
JSON
expect_fail "has no pixel with a disparity" "$EVAL" "$TMP/index.json" --methods=bm -q
# A negative ndisp_suggested: an error naming the scene (it fell back to 64 silently).
sed 's/"ndisp_suggested": 16/"ndisp_suggested": -16/' "$TMP/index.json" > "$TMP/neg.json"
expect_fail "t/zero: ndisp_suggested -16: expected an integer in [1, 4094]" "$EVAL" "$TMP/neg.json" --methods=bm -q
expect_fail "--tables=all: expected main, breakdown and/or cropped" "$EVAL" "$DATA" --tables=all
# --dt-params: an unknown name lists the known ones; a bad number says what is expected; a value
# out of a setter's range gets the setter's message.
expect_fail "--dt-params: 'foo=2': expected name=value, name one of alpha, blockSize" "$EVAL" "$DATA" --dt-params=foo=2
expect_fail "--dt-params: 'blockSize=7.5': expected a finite integer" "$EVAL" "$DATA" --dt-params=blockSize=7.5
expect_fail "alpha = 2; expected a value in [0, 1]" "$EVAL" "$DATA" --dt-params=alpha=2

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
