# SPDX-License-Identifier: Apache-2.0
# Embeds the default edge-CNN weights file (models/, docs/weights-format.md) into the library as
# a byte array, so that StereoDTMatcher::create() runs the learned model with no file at run
# time. The generated .cpp is rebuilt when the model file changes.
set(_OPENCV_DT_EMBED_MODEL_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_model_script.cmake)

function(opencv_dt_embed_model)
  cmake_parse_arguments(ARG "" "OUTPUT;MODEL;NAME" "" ${ARGN})
  add_custom_command(OUTPUT ${ARG_OUTPUT}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${ARG_OUTPUT} -DMODEL=${ARG_MODEL} -DNAME=${ARG_NAME}
            -P ${_OPENCV_DT_EMBED_MODEL_SCRIPT}
    DEPENDS ${ARG_MODEL} ${_OPENCV_DT_EMBED_MODEL_SCRIPT}
    COMMENT "Embedding the default edge-CNN model ${ARG_NAME}"
    VERBATIM)
endfunction()
