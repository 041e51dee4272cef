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
#include <string_view>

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

// The range of each compare threshold, for the compare flags and for illum test's notes alike
// (keys as the notes write them): outside it a bound passes every image (alpha 0, a fraction
// above 1) or means nothing.
struct NumberBounds {
  double low, high;
};
inline NumberBounds compareBounds(std::string_view key) {
  if (key == "alpha") return {1e-12, 0.5};
  if (key == "allowed_fraction") return {0, 1};
  if (key == "failpercent" || key == "warnpercent") return {0, 100};
  return {0, INFINITY};  // thresholds: inf never trips
}
inline CLI::Validator numberIn(NumberBounds b) { return numberIn(b.low, b.high); }

inline CLI::Validator finiteNumber() { return numberIn(-DBL_MAX, DBL_MAX); }
// At least `low` and finite; above 0 and finite.
inline CLI::Validator finiteAtLeast(double low) { return numberIn(low, DBL_MAX); }
inline CLI::Validator finitePositive() { return numberIn(0, DBL_MAX, true); }
// At least `low`, infinity allowed (a threshold that never trips).
inline CLI::Validator atLeast(double low) { return numberIn(low, INFINITY); }

}  // namespace illum
