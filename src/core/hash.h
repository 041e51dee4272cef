// Integer hashing used to seed samplers deterministically (DESIGN.md §7).
#pragma once

#include <cstddef>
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

namespace illum {

// 64-bit hash of a byte string, for identities (scene hashes, checkpoint integrity), not for
// security. Eight bytes at a time through a multiply-rotate step, then a 64-bit finaliser
// (constants of MurmurHash3's fmix64). `seed` chains calls: hashBytes(b, n, hashBytes(a, m)).
inline uint64_t hashBytes(const void* data, size_t size, uint64_t seed = 0x243f6a8885a308d3ull) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  uint64_t h = seed ^ (size * 0x9e3779b97f4a7c15ull);
  auto step = [&](uint64_t w) {
    h ^= w * 0x87c37b91114253d5ull;
    h = (h << 31) | (h >> 33);
    h = h * 0x4cf5ad432745937full + 0x52dce729u;
  };
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t w;
    __builtin_memcpy(&w, p + i, 8);
    step(w);
  }
  uint64_t tail = 0;
  for (size_t k = 0; i + k < size; ++k) tail |= uint64_t(p[i + k]) << (8 * k);
  step(tail);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return h;
}

}  // namespace illum
