# SPDX-License-Identifier: Apache-2.0
# The Python module opencv_dt._opencv_dt (pybind11), built by `pip install .` through
# scikit-build-core (pyproject.toml), which installs it with the pure-Python files of
# python/opencv_dt into the package.
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# The docstrings are the public header's doxygen comments.
set(header ${PROJECT_SOURCE_DIR}/include/opencv_dt/stereo_dt_matcher.hpp)
set(docs ${CMAKE_CURRENT_BINARY_DIR}/generated/header_docs.hpp)
add_custom_command(OUTPUT ${docs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/header_docs.py ${header} ${docs}
  DEPENDS ${header} ${CMAKE_CURRENT_SOURCE_DIR}/tools/header_docs.py
  COMMENT "Extracting the docstrings of stereo_dt_matcher.hpp")

pybind11_add_module(_opencv_dt MODULE
  src/module.cpp src/error.cpp src/image_conversion.cpp src/matcher_binding.cpp ${docs})
target_include_directories(_opencv_dt PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                              ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(_opencv_dt PRIVATE opencv_dt)
target_compile_definitions(_opencv_dt PRIVATE OPENCV_DT_VERSION="${PROJECT_VERSION}")
target_compile_options(_opencv_dt PRIVATE -Wall -Wextra)
install(TARGETS _opencv_dt LIBRARY DESTINATION opencv_dt COMPONENT python)
