# SPDX-License-Identifier: Apache-2.0
# stereo_dt_eval: accuracy evaluation (see tools/eval/README.md).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

# The evaluation runner and its tables (evaluation.hpp, header-only, over tools/common); the
# tests include it by relative path, other targets may link this interface target.
add_library(opencv_dt_eval INTERFACE)
target_include_directories(opencv_dt_eval INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opencv_dt_eval INTERFACE opencv_dt opencv_dt_tools_common opencv_core opencv_imgproc opencv_imgcodecs
                                               opencv_calib3d nlohmann_json::nlohmann_json)

add_executable(stereo_dt_eval main.cpp)
target_link_libraries(stereo_dt_eval PRIVATE opencv_dt_eval)
target_compile_options(stereo_dt_eval PRIVATE -Wall -Wextra)
install(TARGETS stereo_dt_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
