// Text in a wide encoding where OBJ and MTL expect ASCII (obj-mtl-spec.md §1.1): read as bytes,
// such a file has no statement the parsers know and would render nothing, so the main OBJ, a
// called OBJ and a material library are each refused with the encoding and the iconv call
// that converts it.
#pragma once

#include <string>
#include <string_view>

namespace illum {

// "UTF-16 little-endian" etc. when `head` (a file's first bytes; 64 are read) starts like text
// in a wide encoding (a byte-order mark, or NUL bytes between ASCII characters), else "".
std::string wideEncodingOfText(std::string_view head);

// "<encoding> text; <format> files are ASCII (or UTF-8): convert it, e.g. iconv -f ... -t UTF-8"
std::string wideEncodingAdvice(const std::string& wide, const char* format);

}  // namespace illum
