# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.16)
project(opencv_dt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build opencv_dt as a shared library" ON)
option(OPENCV_DT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OPENCV_DT_BUILD_SAMPLES "Build the sample programs" ON)
option(OPENCV_DT_BUILD_PERF "Build the Google Benchmark programs" ON)
option(OPENCV_DT_BUILD_TOOLS "Build the evaluation and device tools (tools/eval, tools/device)" ON)
option(OPENCV_DT_CHECK_CL "Check every .cl file with clang's OpenCL front end when clang is found" ON)
# scikit-build-core (pip install .) defines SKBUILD; pyproject.toml then also turns the rest off.
if(DEFINED SKBUILD)
  set(_opencv_dt_python_default ON)
else()
  set(_opencv_dt_python_default OFF)
endif()
option(OPENCV_DT_BUILD_PYTHON "Build the Python module (python/, on when pip builds)" ${_opencv_dt_python_default})

option(OPENCV_DT_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OPENCV_DT_BUILD_FUZZ "Build the libFuzzer target of the weights loader (tests/fuzz; clang only)" OFF)
if(OPENCV_DT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OPENCV_DT_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OPENCV_DT_BUILD_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

include(GNUInstallDirs)
include(cmake/EmbedKernels.cmake)
include(cmake/Doxygen.cmake)  # the `doxygen` target: API docs of include/opencv_dt

# ---- kernels: embedded into the library, checked by clang when present ----
file(GLOB OPENCV_DT_CL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cl/*.cl)
file(GLOB OPENCV_DT_CL_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cl/*.h)
opencv_dt_embed_kernels(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp
                        SOURCES ${OPENCV_DT_CL_SOURCES} HEADERS ${OPENCV_DT_CL_HEADERS})
if(OPENCV_DT_CHECK_CL)
  opencv_dt_check_kernels(TARGET opencv_dt_check_cl SOURCES ${OPENCV_DT_CL_SOURCES}
                          HEADERS ${OPENCV_DT_CL_HEADERS})
endif()

# ---- the default learned model: embedded, used by StereoDTMatcher::create() ----
include(cmake/EmbedModel.cmake)
set(OPENCV_DT_DEFAULT_MODEL ${CMAKE_CURRENT_SOURCE_DIR}/models/edge_cnn_small.safetensors
    CACHE FILEPATH "edge-CNN weights file embedded as the matcher's default model")
get_filename_component(_opencv_dt_model_name ${OPENCV_DT_DEFAULT_MODEL} NAME)
opencv_dt_embed_model(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_model.cpp
                      MODEL ${OPENCV_DT_DEFAULT_MODEL} NAME ${_opencv_dt_model_name})

# ---- the library ----
# Its sources compile once, into opencv_dt_objects: the shared library opencv_dt is made of
# them and exports only the API (symbols are hidden unless the public header marks them
# OPENCV_DT_EXPORTS, include/opencv_dt/export.hpp), and the internal static library opencv_dt_internal holds the same objects for the
# tests, benchmarks and fuzzer that call the stages directly (they link it instead of opencv_dt).
file(GLOB_RECURSE OPENCV_DT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(opencv_dt_objects OBJECT ${OPENCV_DT_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp
                                     ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_model.cpp)
set_target_properties(opencv_dt_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(opencv_dt_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_dt_objects PUBLIC opencv_core opencv_calib3d
                                        PRIVATE opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json)
# The C++ reference path must round exactly like the kernels (which disable contraction too).
target_compile_options(opencv_dt_objects PRIVATE -ffp-contract=off -Wall -Wextra)
if(TARGET opencv_dt_check_cl)
  add_dependencies(opencv_dt_objects opencv_dt_check_cl)
endif()
if(OPENCV_DT_BUILD_FUZZ)
  target_compile_options(opencv_dt_objects PRIVATE -fsanitize=fuzzer-no-link)  # coverage for the fuzzer
endif()

add_library(opencv_dt $<TARGET_OBJECTS:opencv_dt_objects>)
add_library(opencv_dt::opencv_dt ALIAS opencv_dt)
target_include_directories(opencv_dt
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(opencv_dt PUBLIC opencv_core opencv_calib3d
                                PRIVATE opencv_imgproc Eigen3::Eigen nlohmann_json::nlohmann_json)
set_target_properties(opencv_dt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# Internal, not installed: the API and the stages (src/ headers), for tests/, perf/, tests/fuzz.
add_library(opencv_dt_internal STATIC EXCLUDE_FROM_ALL $<TARGET_OBJECTS:opencv_dt_objects>)
target_include_directories(opencv_dt_internal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(opencv_dt_internal PUBLIC opencv_core opencv_calib3d opencv_imgproc)

# ---- install: headers, library, CMake package, pkg-config ----
install(TARGETS opencv_dt EXPORT opencv_dtTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/opencv_dt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT opencv_dtTargets NAMESPACE opencv_dt::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_dt)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/opencv_dtConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/opencv_dtConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_dt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/opencv_dtConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/opencv_dtConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/opencv_dtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/opencv_dt)
string(REGEX REPLACE "[^/]+" ".." OPENCV_DT_PC_TO_PREFIX "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/opencv_dt.pc.in ${CMAKE_CURRENT_BINARY_DIR}/opencv_dt.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/opencv_dt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Disparity files, metrics and command-line checks of the sample and the evaluation tool.
if(OPENCV_DT_BUILD_SAMPLES OR OPENCV_DT_BUILD_TESTS OR OPENCV_DT_BUILD_TOOLS)
  add_subdirectory(tools/common)
endif()
if(OPENCV_DT_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
enable_testing()
if(OPENCV_DT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(OPENCV_DT_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(OPENCV_DT_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(OPENCV_DT_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/eval/CMakeLists.txt)
  add_subdirectory(tools/eval)
endif()
if(OPENCV_DT_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/device/CMakeLists.txt)
  add_subdirectory(tools/device)
endif()
if(OPENCV_DT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
