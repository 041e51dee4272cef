#include "app/shell_quote.h"

#include <algorithm>
#include <cctype>
#include <cstring>

namespace illum {

std::string shellQuote(std::string_view s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string shellWord(std::string_view s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_@%+=:,./-", c);
  });
  return plain ? std::string(s) : shellQuote(s);
}

std::string shellCommandLine(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) line += (i ? " " : "") + shellWord(argv[i]);
  return line;
}

std::string sbatchQuote(std::string_view s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string sbatchFilePattern(std::string_view s) {
  std::string p;
  for (char c : s) p += c == '%' ? std::string("%%") : std::string(1, c);
  return p;
}

}  // namespace illum
