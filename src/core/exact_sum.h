// Exact sums of samples: each sample is rounded once to a multiple of 2^-frac and the multiples
// are added as 128-bit integers. Integer addition is associative, so a pixel's sum is the same
// bits however its samples were split: passes, tiles, threads, an interrupted and resumed
// render, or sample ranges rendered on different machines and merged (issue #8; DESIGN.md §7).
// Floating-point sums would differ in their last bits between ((a + b) + c) and (a + (b + c)).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace illum {

using ExactSum = __int128;

// Fraction bits of each kind of sum. A channel's per-sample magnitude limit m (2^k) and the
// most samples a pixel may take (2^24, --spp's limit) must keep k + frac + 24 below 127.
//   radiance, alpha, albedo, normal: samples below 2^40 (1.1e12), resolution 2^-56 (1.4e-17);
//   squared radiance (variance): values clamped to 2^31 before squaring, resolution 2^-40;
//   depth and position: the supported scene range, below 2^40, resolution 2^-32 (2.3e-10).
inline constexpr int kRadianceFrac = 56;
inline constexpr int kSquareFrac = 40;
inline constexpr int kDistanceFrac = 32;
inline constexpr double kRadianceLimit = 1099511627776.0;  // 2^40
inline constexpr double kSquareInputLimit = 2147483648.0;  // 2^31

namespace detail {
// toExact() from x's bits: the mantissa shifted into place, for any finite x.
inline ExactSum toExactByBits(double x, int frac) {
  const uint64_t bits = std::bit_cast<uint64_t>(x);
  const int exponent = int((bits >> 52) & 0x7ff);
  // Zero and subnormals round to 0; so do NaN and infinity, which would otherwise shift the
  // mantissa past 128 bits (callers pass finite values: this only keeps a bug harmless).
  if (exponent == 0 || exponent == 0x7ff) return 0;
  const uint64_t mantissa = (bits & ((uint64_t(1) << 52) - 1)) | (uint64_t(1) << 52);
  const int shift = exponent - 1075 + frac;  // x = mantissa * 2^(exponent - 1075)
  ExactSum v = 0;
  if (shift >= 0)
    v = ExactSum(mantissa) << shift;
  else if (shift > -54)  // mantissa < 2^53: a shift of 54 or more rounds to 0
    v = ExactSum((mantissa + (uint64_t(1) << (-shift - 1))) >> -shift);
  return (bits >> 63) ? -v : v;
}
}  // namespace detail

// x rounded to the nearest multiple of 2^-frac (ties away from zero). x must be finite with
// |x| * 2^frac below 2^126; values below 2^-1022 are 0.
//
// Samples of ordinary size take a branch-free path in 64-bit integers (the film adds several
// per sample, and toExactByBits' branch on the shift's sign mispredicts as values cross
// 2^-4): a = |x| 2^frac is exact, and so is a - trunc(a) (trunc(a) <= a < trunc(a) + 1), so
// the comparison with 0.5 rounds exactly as the shift does.
inline ExactSum toExact(double x, int frac) {
  const double scale = std::bit_cast<double>(uint64_t(1023 + frac) << 52);  // 2^frac
  const double a = std::abs(x) * scale;
  if (!(a < 0x1p62)) [[unlikely]]
    return detail::toExactByBits(x, frac);
  const int64_t whole = int64_t(a);
  int64_t r = whole + int64_t(a - double(whole) >= 0.5);
  const int64_t negative = int64_t(std::bit_cast<uint64_t>(x) >> 63);
  r = (r ^ -negative) + negative;  // -r when x is negative
  return ExactSum(r);
}

// toExact(double(x), frac) for a float x (the film's samples are floats): a float of magnitude
// in [2^(23 - frac), 2^(62 - frac)) is m 2^e with a 24-bit m and e >= -frac, so x 2^frac is
// already an integer below 2^62, which the conversion takes exactly; there is nothing to round.
// One range test on the bits instead of toExact's rounding, for most samples.
inline ExactSum toExactFloat(float x, int frac) {
  const uint32_t magnitude = std::bit_cast<uint32_t>(x) & 0x7fffffffu;
  // The bits of 2^(23 - frac) and 2^(62 - frac) (frac in [0, 149]: exponents 23 - frac >= -126).
  const uint32_t lowest = uint32_t(127 + 23 - frac) << 23, above = uint32_t(127 + 62 - frac) << 23;
  if (frac <= 149 && frac >= 0 && magnitude - lowest < above - lowest) [[likely]] {
    const double scale = std::bit_cast<double>(uint64_t(1023 + frac) << 52);  // 2^frac
    return ExactSum(int64_t(double(x) * scale));
  }
  return toExact(double(x), frac);
}

// The sum as a double (rounded to 53 bits once). Sums that fit 64 bits convert in one
// instruction (the same correctly rounded value as the 128-bit conversion, a libgcc call), and
// scaling by 2^-frac is exact for every sum of at least one unit, as ldexp is.
inline double fromExact(ExactSum s, int frac) {
  const double scale = std::bit_cast<double>(uint64_t(1023 - frac) << 52);  // 2^-frac
  const bool small = s == ExactSum(int64_t(s));
  return (small ? double(int64_t(s)) : double(s)) * scale;
}

}  // namespace illum
