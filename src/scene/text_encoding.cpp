#include "scene/text_encoding.h"

#include <fmt/format.h>

#include <algorithm>

namespace illum {

std::string wideEncodingOfText(std::string_view head) {
  const auto* b = reinterpret_cast<const unsigned char*>(head.data());
  const size_t n = std::min<size_t>(head.size(), 64);
  if (n >= 4 && b[0] == 0xff && b[1] == 0xfe && b[2] == 0 && b[3] == 0)
    return "UTF-32 little-endian (with a byte-order mark)";
  if (n >= 4 && b[0] == 0 && b[1] == 0 && b[2] == 0xfe && b[3] == 0xff)
    return "UTF-32 big-endian (with a byte-order mark)";
  if (n >= 2 && b[0] == 0xff && b[1] == 0xfe)
    return "UTF-16 little-endian (with a byte-order mark)";
  if (n >= 2 && b[0] == 0xfe && b[1] == 0xff) return "UTF-16 big-endian (with a byte-order mark)";
  // Without a mark: count NULs by position modulo 4 over the first bytes.
  size_t zeros[4] = {}, total = 0;
  for (size_t i = 0; i < n; ++i)
    if (b[i] == 0) ++zeros[i % 4], ++total;
  if (n < 8 || total < n / 3) return {};
  const size_t quarter = n / 4;
  if (zeros[1] >= quarter && zeros[2] >= quarter && zeros[3] >= quarter && zeros[0] == 0)
    return "UTF-32 little-endian";
  if (zeros[0] >= quarter && zeros[1] >= quarter && zeros[2] >= quarter && zeros[3] == 0)
    return "UTF-32 big-endian";
  if (zeros[1] + zeros[3] >= n / 2 - 1 && zeros[0] + zeros[2] == 0) return "UTF-16 little-endian";
  if (zeros[0] + zeros[2] >= n / 2 - 1 && zeros[1] + zeros[3] == 0) return "UTF-16 big-endian";
  return {};
}

std::string wideEncodingAdvice(const std::string& wide, const char* format) {
  // "UTF-16 little-endian ..." -> iconv's name "UTF-16LE".
  const std::string iconvName =
      wide.substr(0, 6) + (wide.find("little") != std::string::npos ? "LE" : "BE");
  return fmt::format(
      "{} text; {} files are ASCII (or UTF-8): convert it, e.g. iconv -f {} -t UTF-8", wide, format,
      iconvName);
}

}  // namespace illum
