# SPDX-License-Identifier: Apache-2.0
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio viz)

# The sample's calibration, 3D output and video input, apart from its command line so that the
# tests (tests/sample) link them too.
add_library(stereo_dt_sample_support STATIC stereo_calibration.cpp stereo_geometry.cpp
                                            stereo_rectifier.cpp frame_source.cpp frame_loop.cpp
                                            sample_3d_video.cpp)
target_include_directories(stereo_dt_sample_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stereo_dt_sample_support PUBLIC opencv_dt opencv_dt_tools_common opencv_core opencv_imgcodecs opencv_imgproc
                                                      opencv_calib3d opencv_videoio opencv_viz)
target_compile_options(stereo_dt_sample_support PRIVATE -Wall -Wextra)

add_executable(stereo_dt_match stereo_dt_match.cpp)
target_link_libraries(stereo_dt_match PRIVATE opencv_dt stereo_dt_sample_support opencv_imgcodecs opencv_imgproc)
install(TARGETS stereo_dt_match RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
