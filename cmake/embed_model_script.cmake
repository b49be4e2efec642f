# SPDX-License-Identifier: Apache-2.0
# cmake -DOUTPUT=out.cpp -DMODEL=file.safetensors -DNAME=name -P embed_model_script.cmake
# Writes cv::dt::builtinModel(): the file's bytes and its name (src/builtin_model.hpp).
file(READ ${MODEL} hex HEX)
string(LENGTH "${hex}" nhex)
math(EXPR nbytes "${nhex} / 2")
# Two hex digits per byte -> "0x..," (one long line: CMake regexes have no {n} repetition).
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
file(WRITE ${OUTPUT}
"// Generated from ${NAME} by cmake/embed_model_script.cmake; do not edit.\n"
"#include \"builtin_model.hpp\"\n\n"
"namespace cv { namespace dt {\nnamespace {\n"
"const unsigned char kBytes[${nbytes}] = {\n${bytes}\n};\n}  // namespace\n\n"
"BuiltinModel builtinModel()\n{\n    return BuiltinModel{ kBytes, sizeof(kBytes), \"${NAME}\" };\n}\n\n"
"}}  // namespace cv::dt\n")
