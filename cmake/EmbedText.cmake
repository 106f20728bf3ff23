# Invoked by sonovox_embed_text: writes IN's bytes as a C++ string_view named SYM into OUT.
file(READ ${IN} hex HEX)
string(LENGTH "${hex}" n)
math(EXPR bytes "${n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," body "${hex}")
file(WRITE ${OUT}.tmp "#pragma once\n#include <string_view>\n// Generated from ${IN}; do not edit.\nnamespace sonovox::embedded {\ninline constexpr char ${SYM}_data[] = {${body} 0};\ninline constexpr std::string_view ${SYM}{${SYM}_data, ${bytes}};\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
