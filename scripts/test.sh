#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the dependencies, builds opencv_dt with its tests and runs them all (on PoCL when no
# GPU is present), then builds the Python package with pip and runs its tests. CI runs exactly
# this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j 2
# The API documentation of the public header: any doxygen warning fails it.
cmake --build build --target doxygen

# The Python package: `pip wheel .` builds only the library and the module (pyproject.toml);
# installing that wheel is what `pip install .` does. Its tests compare it with the C++ sample.
venv=build/python-venv
/usr/bin/python3 -m venv --system-site-packages --clear "$venv"
rm -rf build/python-wheel
CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" "$venv/bin/pip" wheel --no-deps -q -w build/python-wheel .
"$venv/bin/pip" install -q build/python-wheel/opencv_dt-*.whl
OPENCV_DT_SAMPLE=build/samples/stereo_dt_match "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests

# ASan + UBSan build of the test binary, its reference and OpenCL subsets, the weights fuzzer.
bash scripts/test-sanitizers.sh
