# cmake -DIN=<file> -DOUT=<header> -DNAME=<identifier> -P embed_text.cmake
# Writes OUT declaring `inline constexpr std::string_view NAME` holding the bytes of IN.
file(READ ${IN} text)
string(FIND "${text}" ")bikestab_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )bikestab_embed\"")
endif()
file(WRITE ${OUT} "// Generated from ${IN} by server/embed_text.cmake; do not edit.\n#pragma once\n#include <string_view>\n\n"
  "namespace bikestab::server {\ninline constexpr std::string_view ${NAME} = R\"bikestab_embed(${text})bikestab_embed\";\n}\n")
