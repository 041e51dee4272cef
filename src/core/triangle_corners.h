// The corners of eight triangles in structure-of-arrays form, for lane-parallel code (the hit
// refinement, the diffuse kernel). Each lane's three vertices are read with one 16-byte load
// each and the eight lanes transposed in registers: on Zen 3 that is about three times faster
// than the twelve AVX2 gathers it replaces (three of indices, nine of coordinates), whose
// latencies a lone packet cannot hide. The values are the same floats.
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <vector>

#include "core/math.h"

namespace illum {

// Whether `positions` has the spare element past its last vertex that 16-byte loads of that
// vertex need (loadTriangleCorners8, Embree's SIMD loads of a shared vertex buffer): the mesh
// builders reserve one.
inline bool hasSpareElement(const std::vector<Vec3f>& positions) {
  return positions.capacity() > positions.size();
}

// corners[c][axis] receives lanes 0-7 of corner c's coordinate `axis` for the triangles
// triangles[0, 8) of (indices, positions). Every position must be readable with a 16-byte load:
// the array has one spare element past its last vertex (or padding, as Embree's buffers).
__attribute__((target("avx2"), always_inline)) inline void loadTriangleCorners8(
    const uint32_t* indices, const Vec3f* positions, const uint32_t* triangles,
    float* const corners[3][3]) {
  static_assert(sizeof(Vec3f) == 12);
  const float* base = reinterpret_cast<const float*>(positions);
  for (int c = 0; c < 3; ++c) {
    // Lanes k and k + 4 in the two halves of r[k]: (x, y, z, next) of their corner c.
    __m256 r[4];
    for (int k = 0; k < 4; ++k) {
      const float* lo = base + 3 * size_t(indices[3 * size_t(triangles[k]) + c]);
      const float* hi = base + 3 * size_t(indices[3 * size_t(triangles[k + 4]) + c]);
      r[k] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(lo)), _mm_loadu_ps(hi), 1);
    }
    // A 4x4 transpose within each half.
    const __m256 xy01 = _mm256_unpacklo_ps(r[0], r[1]), zw01 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 xy23 = _mm256_unpacklo_ps(r[2], r[3]), zw23 = _mm256_unpackhi_ps(r[2], r[3]);
    _mm256_store_ps(corners[c][0], _mm256_shuffle_ps(xy01, xy23, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm256_store_ps(corners[c][1], _mm256_shuffle_ps(xy01, xy23, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm256_store_ps(corners[c][2], _mm256_shuffle_ps(zw01, zw23, _MM_SHUFFLE(1, 0, 1, 0)));
  }
}

}  // namespace illum
