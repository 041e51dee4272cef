// UTF-8 checks for text read from files: what the diagnostics quote as written and what the JSON
// writer may emit as it is (everything else is escaped, README Security).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace illum {

struct Utf8Sequence {
  size_t length = 0;  // bytes of the well-formed sequence at the position; 0 when ill-formed
  uint32_t code = 0;  // its code point
};

// The UTF-8 sequence starting at text[i]: overlong forms, surrogates, code points above
// U+10FFFF and sequences cut short are ill-formed (length 0).
inline Utf8Sequence utf8SequenceAt(std::string_view text, size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  const size_t len = c < 0x80             ? 1
                     : (c & 0xe0) == 0xc0 ? 2
                     : (c & 0xf0) == 0xe0 ? 3
                     : (c & 0xf8) == 0xf0 ? 4
                                          : 0;
  if (len == 0 || i + len > text.size()) return {};
  uint32_t cp = c & (0x7f >> len);
  if (len == 1) cp = c;
  for (size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(text[i + k]);
    if ((b & 0xc0) != 0x80) return {};
    cp = (cp << 6) | (b & 0x3f);
  }
  static constexpr uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[len] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return {};
  return {len, cp};
}

// C0 controls, DEL and the C1 controls (U+0080-U+009F, which some terminals obey as escapes).
inline bool isControlCharacter(uint32_t code) {
  return code < 0x20 || (code >= 0x7f && code <= 0x9f);
}

}  // namespace illum
