#!/usr/bin/env bash
# Installs the dependencies, builds opencv_dt with its tests and runs them all (on PoCL when no
# GPU is present). CI runs exactly this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j 2
# ASan + UBSan build of the test binary, its reference and OpenCL subsets, the weights fuzzer.
bash scripts/test-sanitizers.sh
