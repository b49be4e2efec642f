# SPDX-License-Identifier: Apache-2.0
# The one internal library of the tests, the benchmarks, the sample and stereo_dt_eval: dataset
# and scene loading (index.json, KITTI, Middlebury 2014), disparity files (PFM, ground truth),
# the error metrics and their regions, OpenCV's matchers as the tools configure them,
# command-line checks, and a writer of (random) weights files for the tests and benchmarks. Internal, not installed.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(opencv_dt_tools_common STATIC cli.cpp dataset.cpp disparity_io.cpp error_regions.cpp)
target_include_directories(opencv_dt_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opencv_dt_tools_common PUBLIC opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
                                             PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(opencv_dt_tools_common PRIVATE -Wall -Wextra)
