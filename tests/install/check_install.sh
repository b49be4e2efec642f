#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the build tree into a scratch prefix, then builds and runs a program against it with
# find_package(opencv_dt) and with pkg-config.
set -euo pipefail
build=$1; src=$(cd "$(dirname "$0")" && pwd); work=$build/install-check
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > /dev/null
cmake -S "$src" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" > /dev/null
cmake --build "$work/consumer" > /dev/null
libdir=$(dirname "$(find "$work/prefix" -name 'libopencv_dt.so' | head -1)")
LD_LIBRARY_PATH=$libdir "$work/consumer/consumer"
flags=$(PKG_CONFIG_PATH=$libdir/pkgconfig pkg-config --cflags --libs opencv_dt)
c++ -std=c++17 "$src/main.cpp" -o "$work/consumer_pc" $flags
LD_LIBRARY_PATH=$libdir "$work/consumer_pc"
