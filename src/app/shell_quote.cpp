#include "app/shell_quote.h"

namespace illum {

std::string shellQuote(std::string_view s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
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
