#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs the weights fuzzer of BUILD_DIR (configured with -DOPENCV_DT_BUILD_FUZZ=ON, see
# README.md here) for SECONDS on the seed corpus: the generated seeds (make_seeds.py), the
# shipped model and the golden models. New inputs go to BUILD_DIR/fuzz-corpus, crashes to
# BUILD_DIR/fuzz-crashes. Usage: run.sh BUILD_DIR SECONDS [libFuzzer options...]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=$1 SECONDS_=$2
shift 2
SEEDS=$BUILD/fuzz-seeds CORPUS=$BUILD/fuzz-corpus CRASHES=$BUILD/fuzz-crashes
mkdir -p "$SEEDS" "$CORPUS" "$CRASHES"
/usr/bin/python3 tests/fuzz/make_seeds.py "$SEEDS"
cp models/*.safetensors tests/data/golden/golden_model.safetensors \
   tests/data/golden/golden_prior_model.safetensors "$SEEDS"/
# The loader's own allocations are all freed: leaks are reported (libFuzzer's default).
"$BUILD"/tests/fuzz/opencv_dt_fuzz_weights -max_total_time="$SECONDS_" -max_len=200000 \
  -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 -artifact_prefix="$CRASHES"/ "$@" \
  "$CORPUS" "$SEEDS"
