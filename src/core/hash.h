// Integer hashing used to seed samplers deterministically (DESIGN.md §7).
#pragma once

#include <cstdint>

namespace illum {

// 32-bit integer finaliser with low bias (constants from C. Wellons' "hash prospector" search).
// Templates on the integer type so that the SIMD kernels hash eight lanes with the same code
// (U = uint32_t or simd::vu); always inlined, as simd.h requires of vector functions.
template <typename U>
[[gnu::always_inline]] constexpr U mixBits(U x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
template <typename U>
[[gnu::always_inline]] constexpr U hashCombineOf(U seed, U value) {
  return mixBits(U(seed ^ (mixBits(value) + 0x9e3779b9u + (seed << 6) + (seed >> 2))));
}

constexpr uint32_t mixBits32(uint32_t x) { return mixBits(x); }
constexpr uint32_t hashCombine(uint32_t seed, uint32_t value) { return hashCombineOf(seed, value); }

template <typename... Rest>
constexpr uint32_t hashValues(uint32_t first, Rest... rest) {
  uint32_t h = mixBits32(first);
  ((h = hashCombine(h, static_cast<uint32_t>(rest))), ...);
  return h;
}

}  // namespace illum
