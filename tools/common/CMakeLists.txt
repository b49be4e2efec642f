# Shared by the sample and stereo_dt_eval: disparity files (PFM, ground truth), the error metrics
# (header-only) and command-line checks. Internal, not installed.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(opencv_dt_tools_common STATIC disparity_io.cpp cli.cpp)
target_include_directories(opencv_dt_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opencv_dt_tools_common PUBLIC opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_options(opencv_dt_tools_common PRIVATE -Wall -Wextra)
