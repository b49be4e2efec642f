find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(stereo_dt_match stereo_dt_match.cpp)
target_link_libraries(stereo_dt_match PRIVATE opencv_dt opencv_dt_tools_common opencv_imgcodecs opencv_imgproc)
install(TARGETS stereo_dt_match RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
