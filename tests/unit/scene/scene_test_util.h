// Helpers shared by the scene tests: diagnostic queries (and the shared temporary directory).
#pragma once

#include <string>
#include <string_view>

#include "core/diagnostics.h"
#include "temp_dir.h"

namespace illum::test {

// Number of warnings at `line` (0 = any line) whose message contains `text`.
inline int countWarnings(const Diagnostics& d, int line, std::string_view text) {
  int n = 0;
  for (const auto& w : d.all())
    if (w.severity == Severity::Warning && (line == 0 || w.line == line) &&
        w.message.find(text) != std::string::npos)
      ++n;
  return n;
}

inline bool hasWarning(const Diagnostics& d, int line, std::string_view text) {
  return countWarnings(d, line, text) > 0;
}

// Every diagnostic, one per line (for a failing expectation's message).
inline std::string allWarnings(const Diagnostics& d) {
  std::string s;
  for (const auto& w : d.all()) s += Diagnostics::format(w) + "\n";
  return s;
}

}  // namespace illum::test
