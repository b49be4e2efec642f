#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the dependencies, builds opencv_dt and computes the disparity of a bundled pair
# (Middlebury 2003 teddy), writing teddy_disparity.png (colour) and teddy_disparity.pfm.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)" --target stereo_dt_match
./build/samples/stereo_dt_match data/middlebury2003/teddy/left.png data/middlebury2003/teddy/right.png \
  --max-disparity=60 --color=teddy_disparity.png --disparity=teddy_disparity.pfm \
  --gt=data/middlebury2003/teddy/disp_gt.png --gt-scale=4
echo "wrote teddy_disparity.png and teddy_disparity.pfm"
