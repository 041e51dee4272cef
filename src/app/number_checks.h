// CLI11 checks for the floating-point flags. CLI::Range, CLI::PositiveNumber and
// CLI::NonNegativeNumber compare with < and >, which NaN passes: `compare --fail nan` let every
// pixel pass and `lookdev --env-intensity nan` rendered a black environment. These refuse NaN,
// and infinity unless a bound is infinite.
#pragma once

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <string>

namespace illum {

// A number in [low, high] (in (low, high] where lowOpen); "inf" passes only where high is
// infinite.
inline CLI::Validator numberIn(double low, double high, bool lowOpen = false) {
  std::string what;
  if (low == -DBL_MAX && high == DBL_MAX)
    what = "a finite number";
  else if (lowOpen && low == 0 && high == DBL_MAX)
    what = "a finite number > 0";
  else if (high == DBL_MAX)
    what = fmt::format("a finite number >= {}", low);
  else if (high == INFINITY)
    what = fmt::format("a number >= {} (or inf)", low);
  else
    what = fmt::format("a number in [{}, {}]", low, high);
  return CLI::Validator(
      [low, high, lowOpen, what](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        const bool above = lowOpen ? v > low : v >= low;
        if (end == begin || *end != '\0' || !(above && v <= high))
          return fmt::format("'{}' is not {}", text, what);
        return {};
      },
      what);
}
inline CLI::Validator finiteNumber() { return numberIn(-DBL_MAX, DBL_MAX); }
// At least `low` and finite; above 0 and finite.
inline CLI::Validator finiteAtLeast(double low) { return numberIn(low, DBL_MAX); }
inline CLI::Validator finitePositive() { return numberIn(0, DBL_MAX, true); }
// At least `low`, infinity allowed (a threshold that never trips).
inline CLI::Validator atLeast(double low) { return numberIn(low, INFINITY); }

}  // namespace illum
