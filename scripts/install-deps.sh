#!/usr/bin/env bash
# Installs the Debian 12 packages opencv_dt needs to build, test and run on the CPU (PoCL), and
# those of the trainer (tools/train: PyTorch on the CPU, whose tests run in the suite).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake pkg-config clang \
  libopencv-dev libopencv-contrib-dev \
  opencl-headers ocl-icd-opencl-dev pocl-opencl-icd clinfo \
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev \
  python3 python3-torch python3-numpy python3-pil python3-pytest \
  > /dev/null
