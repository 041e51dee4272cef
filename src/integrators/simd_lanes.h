// Eight paths at a time for the SIMD kernels (diffuse_kernel.cpp, camera_kernel.cpp): 3-vectors
// of lanes, lane access, and the sampler's dimension groups lane-parallel. Every function is
// forced inline (core/simd.h), so each kernel's ISA clones get their own copies.
#pragma once

#include <immintrin.h>

#include <cstdint>

#include "core/hash.h"
#include "core/math.h"
#include "core/sampler.h"
#include "core/simd.h"

namespace illum::lanes {

using namespace simd;

// Eight lanes of 3-vectors.
struct V3 {
  vf x, y, z;
};
// (Zeros in registers: `V3 v{}` of a lane-filled temporary compiles to a rep stos.)
ILLUM_SIMD_INLINE V3 zero3() { return {splat(0.0f), splat(0.0f), splat(0.0f)}; }
ILLUM_SIMD_INLINE V3 operator+(const V3& a, const V3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
ILLUM_SIMD_INLINE V3 operator-(const V3& a, const V3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
ILLUM_SIMD_INLINE V3 operator*(const V3& a, vf s) { return {a.x * s, a.y * s, a.z * s}; }
ILLUM_SIMD_INLINE V3 operator*(const V3& a, const V3& b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
ILLUM_SIMD_INLINE V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
ILLUM_SIMD_INLINE vf dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
ILLUM_SIMD_INLINE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
ILLUM_SIMD_INLINE V3 normalize(const V3& a) {
  const vf inv = 1.0f / sqrt(dot(a, a));
  return a * inv;
}
ILLUM_SIMD_INLINE V3 select(vi m, const V3& a, const V3& b) {
  return {simd::select(m, a.x, b.x), simd::select(m, a.y, b.y), simd::select(m, a.z, b.z)};
}
ILLUM_SIMD_INLINE void setLane(V3& v, int k, const Vec3f& p) {
  v.x[k] = p.x;
  v.y[k] = p.y;
  v.z[k] = p.z;
}
ILLUM_SIMD_INLINE Vec3f lane(const V3& v, int k) { return {v.x[k], v.y[k], v.z[k]}; }
ILLUM_SIMD_INLINE V3 splat3(const Vec3f& v) { return {splat(v.x), splat(v.y), splat(v.z)}; }

// reverseBits(sobol(index[k], dim)) for eight indices (sobol_detail::sobolReversed, dim >= 1):
// one gather per byte table.
__attribute__((target("avx2"))) inline void sobolReversedAvx2(const uint32_t* index, int dim,
                                                              uint32_t* out) {
  const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
  const int* table = reinterpret_cast<const int*>(sobol_detail::kByteTables.t[dim]);
  const __m256i byte = _mm256_set1_epi32(0xff);
  __m256i r = _mm256_i32gather_epi32(table, _mm256_and_si256(x, byte), 4);
  r = _mm256_xor_si256(
      r, _mm256_i32gather_epi32(table + 256, _mm256_and_si256(_mm256_srli_epi32(x, 8), byte), 4));
  r = _mm256_xor_si256(
      r, _mm256_i32gather_epi32(table + 512, _mm256_and_si256(_mm256_srli_epi32(x, 16), byte), 4));
  r = _mm256_xor_si256(r, _mm256_i32gather_epi32(table + 768, _mm256_srli_epi32(x, 24), 4));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), r);
}

// The sampler's dimension group `group` for eight (pixel seed, sample index) pairs: the first
// `components` of its four components of sampleDimension(), lane-parallel (the Sobol tables
// are gathered per lane; kAvx2: with AVX2 gathers, which only AVX2 clones may ask for). Each
// component is scrambled on its own, so leaving out one the kernel does not use changes none
// of the others.
template <bool kAvx2 = false>
ILLUM_SIMD_INLINE void sampleGroup(vu pixelSeed, vu index, vu group, uint32_t components,
                                   vf out[4]) {
  using namespace sobol_detail;
  const vu seed = hashCombineOf(mixBits(pixelSeed), group);
  const vu shuffled = reverseBitsOf(laineKarrasOf(reverseBitsOf(index), seed));
  for (uint32_t c = 0; c < components; ++c) {
    const vu componentSeed = mixBits(vu(seed ^ ((c + 1) * 0x9e3779b9u)));
    vu sob = shuffled;  // dimension 0, van der Corput: the bit reversal of the index
    if (c == 1) {
      sob = sobolReversedDim1(shuffled);  // (no tables)
    } else if (c > 1) {
      if constexpr (kAvx2) {
        alignas(32) uint32_t in[kWidth], result[kWidth];
        __builtin_memcpy(in, &shuffled, sizeof in);
        sobolReversedAvx2(in, int(c), result);
        __builtin_memcpy(&sob, result, sizeof sob);
      } else {
        for (int k = 0; k < kWidth; ++k) sob[k] = sobolReversed(shuffled[k], int(c));
      }
    }
    const vu bits = reverseBitsOf(laineKarrasOf(sob, componentSeed));
    // toUnitFloat(): 2^-32, kept strictly below one.
    out[c] =
        min(__builtin_convertvector(bits, vf) * 2.3283064365386963e-10f, splat(0x1.fffffep-1f));
  }
}

}  // namespace illum::lanes
