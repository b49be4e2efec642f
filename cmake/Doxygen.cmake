# SPDX-License-Identifier: Apache-2.0
# The `doxygen` target: the API documentation of the public headers (include/opencv_dt) in
# <build>/docs/api/html. Any doxygen warning (an undocumented method, @param or @return) fails it.
find_package(Doxygen QUIET)
if(NOT DOXYGEN_FOUND)
  message(STATUS "doxygen not found: no `doxygen` target (scripts/install-deps.sh installs it)")
  return()
endif()
set(DOXYGEN_PROJECT_NAME opencv_dt)
set(DOXYGEN_PROJECT_NUMBER ${PROJECT_VERSION})
set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/docs/api)
file(MAKE_DIRECTORY ${DOXYGEN_OUTPUT_DIRECTORY})  # doxygen creates one level only
set(DOXYGEN_GENERATE_HTML YES)
set(DOXYGEN_GENERATE_LATEX NO)
set(DOXYGEN_QUIET YES)
set(DOXYGEN_WARNINGS YES)
set(DOXYGEN_WARN_IF_UNDOCUMENTED YES)
set(DOXYGEN_WARN_IF_DOC_ERROR YES)
set(DOXYGEN_WARN_NO_PARAMDOC YES)
set(DOXYGEN_WARN_AS_ERROR FAIL_ON_WARNINGS)
set(DOXYGEN_FULL_PATH_NAMES NO)
set(DOXYGEN_HAVE_DOT NO)
# OpenCV's export and wrapper markers expand to nothing for doxygen, as in OpenCV's own docs.
set(DOXYGEN_ENABLE_PREPROCESSING YES)
set(DOXYGEN_MACRO_EXPANSION YES)
set(DOXYGEN_EXPAND_ONLY_PREDEF YES)
set(DOXYGEN_PREDEFINED "CV_EXPORTS=" "CV_EXPORTS_W=" "CV_WRAP=" "CV_OUT=" "CV_IN_OUT="
                       "CV_FINAL=" "CV_OVERRIDE=" "CV_PROP_RW=" "CV_EXPORTS_W_SIMPLE=")
doxygen_add_docs(doxygen ${PROJECT_SOURCE_DIR}/include/opencv_dt
                 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                 COMMENT "API documentation (doxygen) of include/opencv_dt")
