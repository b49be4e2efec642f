# SPDX-License-Identifier: Apache-2.0
# opencv_dt_perf: Google Benchmark timings of StereoDTMatcher::compute() next to OpenCV's
# StereoSGBM (MODE_SGBM_3WAY) and StereoBM on the same input and disparity range.
# OPENCV_DT_PERF_IMGCODECS=OFF: no opencv_imgcodecs (whose image libraries are ~150 MB): the input
# pair then comes from OPENCV_DT_PERF_INPUT (a cv::FileStorage file) or is synthetic; for
# machines without OpenCV's packages (tools/device/gpu_bench.sh).
option(OPENCV_DT_PERF_IMGCODECS "opencv_dt_perf reads the KITTI pair's PNGs with opencv_imgcodecs" ON)
find_package(benchmark REQUIRED)
if(OPENCV_DT_PERF_IMGCODECS)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
  set(OPENCV_DT_PERF_CODECS opencv_imgcodecs)
else()
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
  set(OPENCV_DT_PERF_CODECS)
endif()

add_executable(opencv_dt_perf perf_stereo.cpp perf_bandwidth.cpp perf_cnn.cpp fused_traffic.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(opencv_dt_perf PRIVATE opencv_dt_internal ${OPENCV_DT_PERF_CODECS} opencv_imgproc opencv_calib3d
                                             nlohmann_json::nlohmann_json benchmark::benchmark)
# OpenCV's matchers as the evaluation tool configures them (tools/common/opencv_matchers.hpp,
# header-only): the include folder only, since the library itself needs opencv_imgcodecs.
target_include_directories(opencv_dt_perf PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)
target_compile_definitions(opencv_dt_perf PRIVATE OPENCV_DT_PERF_IMGCODECS=$<BOOL:${OPENCV_DT_PERF_IMGCODECS}>)
# (tools/common also holds the writer of the "_CNN" rows' random model, header-only.)
target_include_directories(opencv_dt_perf PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the bandwidth and CNN rows time stages
target_compile_definitions(opencv_dt_perf PRIVATE OPENCV_DT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_compile_options(opencv_dt_perf PRIVATE -Wall -Wextra)

# CI smoke run: tiny sizes, one iteration each, not a timing.
add_test(NAME perf.smoke COMMAND opencv_dt_perf --benchmark_min_time=0)
set_tests_properties(perf.smoke PROPERTIES ENVIRONMENT "OPENCV_DT_PERF_TINY=1" TIMEOUT 300)
