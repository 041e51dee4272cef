// Integer hashing used to seed samplers deterministically (DESIGN.md §7).
#pragma once

#include <cstdint>

namespace illum {

// 32-bit integer finaliser with low bias (constants from C. Wellons' "hash prospector" search).
constexpr uint32_t mixBits32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

constexpr uint32_t hashCombine(uint32_t seed, uint32_t value) {
  return mixBits32(seed ^ (mixBits32(value) + 0x9e3779b9u + (seed << 6) + (seed >> 2)));
}

template <typename... Rest>
constexpr uint32_t hashValues(uint32_t first, Rest... rest) {
  uint32_t h = mixBits32(first);
  ((h = hashCombine(h, static_cast<uint32_t>(rest))), ...);
  return h;
}

}  // namespace illum
