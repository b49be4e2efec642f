#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The sanitizer part of scripts/test.sh: a clang build with AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan, only the test binary and the weights fuzzer), the C++
# reference tests and a subset of the OpenCL ones under it, then the weights fuzzer for
# FUZZ_SECONDS (default 45; tests/fuzz/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DOPENCV_DT_SANITIZE=ON -DOPENCV_DT_BUILD_FUZZ=ON -DOPENCV_DT_BUILD_PERF=OFF \
      -DOPENCV_DT_BUILD_SAMPLES=OFF > /dev/null
cmake --build build-asan -j "$(nproc)" --target opencv_dt_tests opencv_dt_fuzz_weights

# The reference path, the loader, the parameters and the tools' code; on OpenCL (PoCL) the
# small stage tests and the robustness ones (threads, NaN weights, output range).
REFERENCE='*Reference*:ApiParameters.*:ApiBadInput.*:ApiWeights.*:SafetensorsFile.*:EdgeCnnFile.*:EvalMetrics.*:FusedTraffic.*:Robust*'
OPENCL='AwkwardSizes/CostVolumeStage.*:AwkwardSizes/WtaStage.*:AwkwardSizes/LrCheckStage.*:AwkwardSizes/EdgeWeightsStage.*:LrCheckOcl.*'
# detect_leaks=0: PoCL and OpenCV's OpenCL runtime keep their device, program and thread
# allocations until exit by design (no leak of ours: the fuzzer runs with leak detection on).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Two shards side by side (gtest's sharding), one per core of CI.
pids=()
for shard in 0 1; do
  GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard \
    build-asan/tests/opencv_dt_tests --gtest_filter="$REFERENCE:$OPENCL" --gtest_brief=1 &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done  # both shards finish, either may fail
[ "$status" -eq 0 ]
unset ASAN_OPTIONS UBSAN_OPTIONS

# A fixed seed: CI replays the same input sequence each time (a new find is a real, repeatable
# crash); longer random runs are for by hand (tests/fuzz/README.md).
bash tests/fuzz/run.sh build-asan "${FUZZ_SECONDS:-45}" -seed=1
