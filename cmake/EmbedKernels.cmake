# SPDX-License-Identifier: Apache-2.0
# Embeds the OpenCL sources into the library as C++ string literals, so an installed library
# needs no kernel files at run time; the shared headers (HEADERS, cl/*.h) are pasted in place of
# their #include lines. The generated file is rebuilt whenever a .cl or a header changes.
set(_OPENCV_DT_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_kernels_script.cmake)

function(opencv_dt_embed_kernels)
  cmake_parse_arguments(ARG "" "OUTPUT" "SOURCES;HEADERS" ${ARGN})
  add_custom_command(OUTPUT ${ARG_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${ARG_OUTPUT} "-DSOURCES=${ARG_SOURCES}"
            -P ${_OPENCV_DT_EMBED_SCRIPT}
    DEPENDS ${ARG_SOURCES} ${ARG_HEADERS} ${_OPENCV_DT_EMBED_SCRIPT}
    COMMENT "Embedding OpenCL kernels"
    VERBATIM)
endfunction()

# Syntax-checks every kernel with clang's OpenCL C 1.2 front end (the shared headers found next
# to the .cl files); the build fails on errors.
function(opencv_dt_check_kernels)
  cmake_parse_arguments(ARG "" "TARGET" "SOURCES;HEADERS" ${ARGN})
  find_program(OPENCV_DT_CLANG NAMES clang clang-16 clang-15 clang-14)
  if(NOT OPENCV_DT_CLANG)
    message(STATUS "opencv_dt: clang not found, OpenCL kernels are not checked at build time")
    return()
  endif()
  set(stamps)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated)
  foreach(src ${ARG_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    get_filename_component(dir ${src} DIRECTORY)
    set(stamp ${CMAKE_CURRENT_BINARY_DIR}/generated/${name}.cl.checked)
    add_custom_command(OUTPUT ${stamp}
      COMMAND ${OPENCV_DT_CLANG} -x cl -cl-std=CL1.2 -Xclang -finclude-default-header
              -fsyntax-only -Werror=implicit-function-declaration -I ${dir} ${src}
      COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
      DEPENDS ${src} ${ARG_HEADERS}
      COMMENT "Checking ${name}.cl with clang (OpenCL C 1.2)"
      VERBATIM)
    list(APPEND stamps ${stamp})
  endforeach()
  add_custom_target(${ARG_TARGET} ALL DEPENDS ${stamps})
endfunction()
