// The hit half of eight SIMD lanes, gathered in AVX2 for the kernels (diffuse_kernel.cpp,
// matte_kernel.cpp): each RayHit field of the eight paths in one gather, and the hit triangles'
// corners loaded and transposed (core/triangle_corners.h).
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "accel/ray_scene.h"
#include "core/triangle_corners.h"
#include "integrators/simd_lanes.h"
#include "scene/model.h"

namespace illum {

// Whether hits[i]'s fields are reachable with 32-bit gather offsets (in 32-bit words).
inline bool hitsGatherable(const std::vector<RayHit>& hits) {
  return hits.size() < size_t(INT32_MAX) / (sizeof(RayHit) / 4);
}

// The barycentrics, distances and triangles of hits[i] for the eight path ids in i.
__attribute__((target("avx2"), always_inline)) inline void gatherRayHitsAvx2(
    const std::vector<RayHit>& hits, __m256i i, simd::vf* b1, simd::vf* b2, simd::vf* t,
    uint32_t triangles[simd::kWidth]) {
  static_assert(sizeof(RayHit) % 4 == 0);
  // RayHit's fields, as 32-bit words from the start of the array.
  const float* words = reinterpret_cast<const float*>(hits.data());
  const __m256i hit = _mm256_mullo_epi32(i, _mm256_set1_epi32(int(sizeof(RayHit) / 4)));
  const __m256i u = _mm256_add_epi32(hit, _mm256_set1_epi32(int(offsetof(RayHit, u) / 4)));
  const __m256i v = _mm256_add_epi32(hit, _mm256_set1_epi32(int(offsetof(RayHit, v) / 4)));
  const __m256i at = _mm256_add_epi32(hit, _mm256_set1_epi32(int(offsetof(RayHit, t) / 4)));
  const __m256i primitive =
      _mm256_add_epi32(hit, _mm256_set1_epi32(int(offsetof(RayHit, primitive) / 4)));
  *b1 = simd::vf(_mm256_i32gather_ps(words, u, 4));
  *b2 = simd::vf(_mm256_i32gather_ps(words, v, 4));
  if (t) *t = simd::vf(_mm256_i32gather_ps(words, at, 4));
  _mm256_store_si256(reinterpret_cast<__m256i*>(triangles),
                     _mm256_i32gather_epi32(reinterpret_cast<const int*>(words), primitive, 4));
}

// The corners of the mesh's triangles[0, 8) in lanes. The positions must have their spare
// element (hasSpareElement), as the mesh builders leave them.
__attribute__((target("avx2"), always_inline)) inline void loadCornerLanesAvx2(
    const TriangleMesh& mesh, const uint32_t* triangles, lanes::V3* corners[3]) {
  alignas(32) float c[3][3][simd::kWidth];
  float* const out[3][3] = {
      {c[0][0], c[0][1], c[0][2]}, {c[1][0], c[1][1], c[1][2]}, {c[2][0], c[2][1], c[2][2]}};
  loadTriangleCorners8(mesh.indices.data(), mesh.positions.data(), triangles, out);
  for (int k = 0; k < 3; ++k) {
    corners[k]->x = simd::vf(_mm256_load_ps(c[k][0]));
    corners[k]->y = simd::vf(_mm256_load_ps(c[k][1]));
    corners[k]->z = simd::vf(_mm256_load_ps(c[k][2]));
  }
}

}  // namespace illum
