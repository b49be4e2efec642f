# SPDX-License-Identifier: Apache-2.0
# libFuzzer target of the weights loader (README.md here). Needs clang (-DCMAKE_CXX_COMPILER=clang++)
# and libFuzzer's runtime (Debian: libclang-rt-14-dev); the library is instrumented for coverage
# by the top-level OPENCV_DT_BUILD_FUZZ option.
add_executable(opencv_dt_fuzz_weights fuzz_weights.cpp)
target_include_directories(opencv_dt_fuzz_weights PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(opencv_dt_fuzz_weights PRIVATE opencv_dt_internal)
target_compile_options(opencv_dt_fuzz_weights PRIVATE -fsanitize=fuzzer)
target_link_options(opencv_dt_fuzz_weights PRIVATE -fsanitize=fuzzer)
