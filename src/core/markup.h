// Text from files and file names inside HTML and XML (illum test's report and JUnit, illum
// compare's JUnit): the five markup characters as references, and what XML 1.0 cannot hold
// (control characters other than tab, newline and carriage return; bytes that are not UTF-8)
// written as the text \xNN, as diagnostics quote them (core/diagnostics.h, printable()). The
// files declare UTF-8, and a case folder named in Latin-1 made the JUnit file ill-formed.
#pragma once

#include <fmt/format.h>

#include <string>
#include <string_view>

#include "core/utf8.h"

namespace illum {

inline std::string markupEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const Utf8Sequence seq = utf8SequenceAt(s, i);
    const bool layout = seq.code == '\t' || seq.code == '\n' || seq.code == '\r';
    if (seq.length == 0 || (isControlCharacter(seq.code) && !layout)) {
      for (size_t k = 0, n = std::max<size_t>(seq.length, 1); k < n; ++k, ++i)
        out += fmt::format("\\x{:02x}", static_cast<unsigned char>(s[i]));
      continue;
    }
    switch (s[i]) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out.append(s.substr(i, seq.length));
    }
    i += seq.length;
  }
  return out;
}

}  // namespace illum
