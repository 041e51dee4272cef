// Deterministic sample generator: every value is a pure function of (pixel, sample index,
// dimension, seed), so images never depend on thread count or tile order (DESIGN.md §7).
//
// Dimensions are taken four at a time from an Owen-scrambled 4-D Sobol sequence; each group of
// four gets its own index shuffle and scramble ("padding"), following Burley 2020, "Practical
// Hash-based Owen Scrambling" (JCGT 9(4)). Direction numbers are generated from the primitive
// polynomials and initial values of Joe & Kuo's table (dimensions 1-4).
#pragma once

#include <array>
#include <cstdint>

#include "core/hash.h"
#include "core/math.h"
#include "core/simd.h"

namespace illum {

namespace sobol_detail {

struct DirectionTable {
  uint32_t v[4][32];
};

// Dimension 0 is the van der Corput sequence; dimensions 1-3 use (degree s, coefficients a,
// initial m) = (1, 0, {1}), (2, 1, {1, 3}), (3, 1, {1, 3, 1}).
constexpr DirectionTable makeDirections() {
  DirectionTable t{};
  for (int k = 0; k < 32; ++k) t.v[0][k] = 1u << (31 - k);
  const int degree[3] = {1, 2, 3};
  const uint32_t coeff[3] = {0, 1, 1};
  const uint32_t m[3][3] = {{1, 0, 0}, {1, 3, 0}, {1, 3, 1}};
  for (int d = 0; d < 3; ++d) {
    const int s = degree[d];
    uint32_t* v = t.v[d + 1];
    for (int k = 0; k < s; ++k) v[k] = m[d][k] << (31 - k);
    for (int k = s; k < 32; ++k) {
      uint32_t x = v[k - s] ^ (v[k - s] >> s);
      for (int j = 1; j < s; ++j)
        if ((coeff[d] >> (s - 1 - j)) & 1u) x ^= v[k - j];
      v[k] = x;
    }
  }
  return t;
}

inline constexpr DirectionTable kDirections = makeDirections();

constexpr uint32_t byteSwap(uint32_t x) { return __builtin_bswap32(x); }
template <typename U>
[[gnu::always_inline]] constexpr U byteSwap(U x) {  // vector lanes
  return (x >> 24) | ((x >> 8) & 0xff00u) | ((x << 8) & 0xff0000u) | (x << 24);
}

// Templates on the integer type (uint32_t or simd::vu): the SIMD kernels scramble eight lanes
// with the same code.
template <typename U>
[[gnu::always_inline]] constexpr U reverseBitsOf(U x) {
  x = byteSwap(x);  // bytes first, then bits within each byte
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  return ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
}
constexpr uint32_t reverseBits(uint32_t x) { return reverseBitsOf(x); }

// Laine-Karras style hash permutation as improved in Burley 2020 (constants from the paper).
template <typename U>
[[gnu::always_inline]] constexpr U laineKarrasOf(U x, U seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}
constexpr uint32_t laineKarras(uint32_t x, uint32_t seed) { return laineKarrasOf(x, seed); }

constexpr uint32_t nestedUniformScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

// The generator matrix applied one byte of the index at a time: table[dim][b][value] is the XOR
// of the direction numbers selected by `value` in byte b. Four lookups per point instead of a
// loop over 32 bits (the shuffled indices use all of them).
struct ByteTables {
  uint32_t t[4][4][256];
};

constexpr ByteTables makeByteTables() {
  ByteTables tables{};
  for (int d = 0; d < 4; ++d)
    for (int b = 0; b < 4; ++b)
      for (uint32_t value = 0; value < 256; ++value) {
        uint32_t x = 0;
        for (int bit = 0; bit < 8; ++bit)
          if (value & (1u << bit)) x ^= kDirections.v[d][b * 8 + bit];
        // Stored bit-reversed: the Owen scramble works on reversed values, and reversal
        // commutes with XOR, so reversing the tables saves a reversal per sample.
        tables.t[d][b][value] = reverseBits(x);
      }
  return tables;
}

inline constexpr ByteTables kByteTables = makeByteTables();

constexpr uint32_t sobolReference(uint32_t index, int dim) {
  uint32_t x = 0;
  for (int k = 0; index; index >>= 1, ++k)
    if (index & 1u) x ^= kDirections.v[dim][k];
  return x;
}

// reverseBits(sobol(index, 1)) without tables. Dimension 1's generator matrix is Pascal's
// triangle mod 2 (m = {1}, s = 1, a = 0: v[k] = v[k-1] ^ v[k-1] >> 1), so by Lucas' theorem
// bit j of the reversed point is the parity of the index bits k whose positions contain j's
// (k & j == j): a superset-parity transform over the five bits of the position, one
// shift-mask-xor step per bit. (Templated for the SIMD lanes, as reverseBitsOf.)
template <typename U>
[[gnu::always_inline]] constexpr U sobolReversedDim1(U x) {
  x ^= (x >> 1) & 0x55555555u;
  x ^= (x >> 2) & 0x33333333u;
  x ^= (x >> 4) & 0x0f0f0f0fu;
  x ^= (x >> 8) & 0x00ff00ffu;
  x ^= (x >> 16) & 0x0000ffffu;
  return x;
}

// reverseBits(sobol(index, dim)).
constexpr uint32_t sobolReversed(uint32_t index, int dim) {
  if (dim == 0) return index;  // van der Corput is the bit reversal of the index
  if (dim == 1) return sobolReversedDim1(index);
  const auto& t = kByteTables.t[dim];
  return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^
         t[3][index >> 24];
}

constexpr uint32_t sobol(uint32_t index, int dim) { return reverseBits(sobolReversed(index, dim)); }

}  // namespace sobol_detail

namespace sobol_detail {
inline float toUnitFloat(uint32_t value) {
  // 2^-32, kept strictly below one.
  return std::min(float(value) * 2.3283064365386963e-10f, 0x1.fffffep-1f);
}
inline uint32_t groupSeed(uint32_t pixelSeed, uint32_t group) {
  return hashValues(pixelSeed, group);
}
// Owen scramble of one component: nestedUniformScramble(sobol(...)) without the redundant
// reversal pair. Each component gets its own scramble seed.
inline float groupSample(uint32_t seedOfGroup, uint32_t shuffledIndex, uint32_t component) {
  const uint32_t seed = mixBits32(seedOfGroup ^ ((component + 1) * 0x9e3779b9u));
  return toUnitFloat(reverseBits(laineKarras(sobolReversed(shuffledIndex, int(component)), seed)));
}
}  // namespace sobol_detail

namespace sobol_detail {
// Groups `group` and `group` + 1 of one path's dimensions (lanes 0-3: the first group's four
// components, 4-7: the next group's), eight lanes at once with AVX2 (core/sampler.cpp; only
// when simd::kernelsUseAvx2()). The values are groupSample()'s, bit for bit.
void groupPairAvx2(uint32_t pixelSeed, uint32_t index, uint32_t group, float out[8]);
}  // namespace sobol_detail

// Owen-scrambled Sobol value in [0, 1) for one (pixel seed, sample index, dimension).
inline float sampleDimension(uint32_t pixelSeed, uint32_t index, uint32_t dim) {
  using namespace sobol_detail;
  const uint32_t seed = groupSeed(pixelSeed, dim >> 2);
  return groupSample(seed, nestedUniformScramble(index, seed), dim & 3u);
}

// The samples of one path. Dimensions are laid out per path segment so that a given decision
// (say, the light choice at the third bounce) always draws from the same dimension. The
// per-group index shuffle is computed once per group of four dimensions; values are identical
// to sampleDimension().
class PathSampler {
 public:
  static constexpr uint32_t kCameraDims = 8;
  static constexpr uint32_t kDimsPerBounce = 12;

  PathSampler(uint32_t pixelSeed, uint32_t sampleIndex)
      : pixelSeed_(pixelSeed), index_(sampleIndex) {}

  void startCamera() { dim_ = 0; }
  void startBounce(int bounce) { dim_ = kCameraDims + uint32_t(bounce) * kDimsPerBounce; }
  __attribute__((always_inline)) float next1() {
    const uint32_t group = dim_ >> 2;
    uint32_t slot = group - firstGroup_;  // 0 or 1 when cached (wraps past 1 below it)
    if (slot > 1) {
      fillGroups(group);
      slot = 0;
    }
    return values_[4 * slot + (dim_++ & 3u)];
  }
  Vec2f next2() {
    float a = next1();
    return {a, next1()};
  }
  // A uniform value for decisions whose number per path is not fixed (passing through partly
  // covered surfaces): hashed from the path's identity and (a, b), still a pure function.
  float hashed(uint32_t a, uint32_t b) const {
    return sobol_detail::toUnitFloat(hashValues(pixelSeed_, index_, a, b, 0x5bd1e995u));
  }

 private:
  // The values of `group` and the group after it: a segment's dimensions span two groups (the
  // camera's dimensions 0-4, a bounce's 0-6), which one eight-lane AVX2 pass computes for
  // about the price of one group in scalar code. Values are those of sampleDimension().
  // (Kept out of line: next1() is then small enough to inline where paths draw their values.)
  __attribute__((noinline)) void fillGroups(uint32_t group) {
    using namespace sobol_detail;
    firstGroup_ = group;
    if (simd::kernelsUseAvx2()) {
      groupPairAvx2(pixelSeed_, index_, group, values_);
      return;
    }
    for (uint32_t g = 0; g < 2; ++g) {
      const uint32_t seed = groupSeed(pixelSeed_, group + g);
      const uint32_t shuffled = nestedUniformScramble(index_, seed);
      for (uint32_t c = 0; c < 4; ++c) values_[4 * g + c] = groupSample(seed, shuffled, c);
    }
  }

  uint32_t pixelSeed_;
  uint32_t index_;
  uint32_t dim_ = 0;
  uint32_t firstGroup_ = 0x80000000u;  // none cached (dimensions stay far below 2^33)
  float values_[8] = {};
};

inline uint32_t pixelSeed(int x, int y, uint32_t seed) {
  return hashValues(uint32_t(x), uint32_t(y), seed, 0x1111u);
}

}  // namespace illum
