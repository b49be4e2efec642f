#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages opencv_dt needs to build, test and run on the CPU (PoCL), and
# clang's sanitizer and libFuzzer runtimes (scripts/test-sanitizers.sh), those of the trainer
# (tools/train: PyTorch on the CPU, whose tests run in the suite) and of the Python package
# (python/: pip builds it in a venv against Debian's python3-dev; its tests and sample use cv2 and
# numpy; scikit-build-core and pybind11 come from PyPI through pip), and doxygen for the API
# documentation (the `doxygen` target).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config clang libclang-rt-14-dev doxygen \
  libopencv-dev libopencv-contrib-dev \
  opencl-headers ocl-icd-opencl-dev pocl-opencl-icd clinfo \
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev \
  python3 python3-torch python3-numpy python3-pil python3-pytest \
  python3-dev python3-venv python3-pybind11 python3-opencv \
  > /dev/null
