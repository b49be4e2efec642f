# SPDX-License-Identifier: Apache-2.0
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB OPENCV_DT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# With the benchmarks' traffic model (perf/fused_traffic.cpp), whose counts test_fused.cpp checks.
add_executable(opencv_dt_tests ${OPENCV_DT_TEST_SOURCES} ${PROJECT_SOURCE_DIR}/perf/fused_traffic.cpp)
target_include_directories(opencv_dt_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${PROJECT_SOURCE_DIR}/perf)
# ximgproc (libopencv-contrib-dev): the right view fed to its WLS filter (test_right_view.cpp).
find_package(OpenCV 4 REQUIRED COMPONENTS ximgproc)
target_link_libraries(opencv_dt_tests PRIVATE opencv_dt_internal opencv_dt_tools_common opencv_imgcodecs opencv_imgproc
                                              opencv_calib3d opencv_ximgproc nlohmann_json::nlohmann_json
                                              GTest::gtest GTest::gtest_main)
target_compile_definitions(opencv_dt_tests PRIVATE
  OPENCV_DT_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  OPENCV_DT_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  OPENCV_DT_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_compile_options(opencv_dt_tests PRIVATE -ffp-contract=off)

# The suite runs on OpenCL (PoCL in CI): the library picks the device itself, and the matcher's
# tests demand OpenCL, so a machine without a device fails instead of skipping.
gtest_discover_tests(opencv_dt_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# OpenCV's own context: a separate binary run with OpenCV using the CPU device (PoCL is
# invisible to OpenCV without this variable), covering the "OpenCV's context and queue" path and
# cv::ocl::setUseOpenCL(false).
add_executable(opencv_dt_tests_opencv_context opencv_context/test_opencv_context.cpp)
# The video tests hold OpenCV's queue with an OpenCL user event (the OpenCL C API) and count
# programs (src/ocl/program.hpp).
find_package(OpenCL REQUIRED)
target_include_directories(opencv_dt_tests_opencv_context PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opencv_dt_tests_opencv_context PRIVATE opencv_dt_internal OpenCL::OpenCL GTest::gtest GTest::gtest_main)
add_test(NAME opencv_context COMMAND opencv_dt_tests_opencv_context)
set_tests_properties(opencv_context PROPERTIES ENVIRONMENT "OPENCV_OPENCL_DEVICE=:CPU:" TIMEOUT 300)

# `cmake --install` gives a usable package: find_package(opencv_dt) and pkg-config both work.
add_test(NAME install_and_consume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)

# The shared library exports its API and nothing of its internals (-fvisibility=hidden).
if(BUILD_SHARED_LIBS)
  add_test(NAME library_exports_only_api
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_exports.sh $<TARGET_FILE:opencv_dt>)
endif()

# The trainer's tests (tools/train/tests, pytest): gradcheck of the DT, training steps, export,
# and the library loading an export (through the sample). Debian's python3 is the one with
# python3-torch (scripts/install-deps.sh); a missing torch fails the test, it does not skip.
find_program(OPENCV_DT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(OPENCV_DT_PYTHON NAMES python3)
# Both use the eval tool too (tools/eval, OPENCV_DT_BUILD_TOOLS), added after this folder.
if(TARGET stereo_dt_match AND OPENCV_DT_BUILD_TOOLS)
add_test(NAME trainer_python
         COMMAND ${OPENCV_DT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tools/train/tests)
set_tests_properties(trainer_python PROPERTIES TIMEOUT 600
                     ENVIRONMENT "OPENCV_DT_SAMPLE=$<TARGET_FILE:stereo_dt_match>;OPENCV_DT_EVAL=$<TARGET_FILE:stereo_dt_eval>;PYTHONDONTWRITEBYTECODE=1")
endif()

# The sample's calibration reader, 3D output and video input (samples/), and the sample run end
# to end on synthetic scenes, videos and sequences.
if(TARGET stereo_dt_sample_support)
  file(GLOB OPENCV_DT_SAMPLE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sample/*.cpp)
  add_executable(opencv_dt_sample_tests ${OPENCV_DT_SAMPLE_TEST_SOURCES})
  target_include_directories(opencv_dt_sample_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(opencv_dt_sample_tests PRIVATE stereo_dt_sample_support opencv_dt GTest::gtest GTest::gtest_main)
  target_compile_definitions(opencv_dt_sample_tests PRIVATE OPENCV_DT_SAMPLE="$<TARGET_FILE:stereo_dt_match>"
                                                     OPENCV_DT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_dependencies(opencv_dt_sample_tests stereo_dt_match)
  gtest_discover_tests(opencv_dt_sample_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The sample's and the evaluation tool's command-line hygiene: exit codes and messages.
if(TARGET stereo_dt_match AND OPENCV_DT_BUILD_TOOLS)
add_test(NAME cli_hygiene
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_cli.sh $<TARGET_FILE:stereo_dt_match>
                 $<TARGET_FILE:stereo_dt_eval> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_hygiene PROPERTIES TIMEOUT 300)
endif()
