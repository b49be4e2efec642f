#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The dynamic symbols libopencv_dt.so defines: the API (cv::dt::StereoDTMatcher's static
# functions and typeinfo) and the C++ standard library's template instances that the compiler
# emits as weak symbols (std::, which libstdc++ declares with default visibility); nothing else.
set -euo pipefail
lib=$1
syms=$(nm -DC --defined-only "$lib" | cut -d' ' -f3-)
for want in 'cv::dt::StereoDTMatcher::create(int, int, int)' 'typeinfo for cv::dt::StereoDTMatcher'; do
  grep -qxF "$want" <<< "$syms" || { echo "FAIL: $lib does not export $want"; exit 1; }
done
extra=$(grep -vE '^(cv::dt::StereoDTMatcher::|typeinfo (name )?for (cv::dt::StereoDTMatcher$|std::)|(void |bool )?std::|__bss_start$|_edata$|_end$)' <<< "$syms" || true)
if [ -n "$extra" ]; then
  echo "FAIL: $lib exports more than its API:"; echo "$extra" | head -20; exit 1
fi
echo "ok: $(wc -l <<< "$syms") exported symbols, the API and std:: template instances only"
