// loadTriangleCorners8: the eight triangles' corners, transposed into lanes, are their vertices'
// coordinates exactly, whatever the triangles (repeated, the mesh's last vertex).
#include "core/triangle_corners.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace illum {
namespace {

__attribute__((target("avx2"))) void load8(const std::vector<uint32_t>& indices,
                                           const std::vector<Vec3f>& positions,
                                           const uint32_t* triangles, float* const out[3][3]) {
  loadTriangleCorners8(indices.data(), positions.data(), triangles, out);
}

TEST(TriangleCorners, EightLanesHoldEachTrianglesVerticesExactly) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "the loader is AVX2 code";
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-100, 100);
  std::vector<Vec3f> positions(1000);
  positions.reserve(positions.size() + 1);  // the spare element the loader reads into
  for (Vec3f& p : positions) p = Vec3f(u(rng), u(rng), u(rng));
  std::vector<uint32_t> indices(3 * 500);
  for (uint32_t& i : indices) i = uint32_t(rng() % positions.size());
  indices[3 * 7 + 2] = uint32_t(positions.size() - 1);  // the last vertex
  for (int trial = 0; trial < 200; ++trial) {
    alignas(32) uint32_t triangles[8];
    for (uint32_t& t : triangles) t = uint32_t(rng() % 500);
    if (trial == 0) triangles[3] = 7;
    if (trial == 1)
      for (uint32_t& t : triangles) t = 7;  // every lane the same triangle
    alignas(32) float c[3][3][8];
    float* const out[3][3] = {
        {c[0][0], c[0][1], c[0][2]}, {c[1][0], c[1][1], c[1][2]}, {c[2][0], c[2][1], c[2][2]}};
    load8(indices, positions, triangles, out);
    for (int k = 0; k < 8; ++k)
      for (int corner = 0; corner < 3; ++corner) {
        const Vec3f& p = positions[indices[3 * triangles[k] + uint32_t(corner)]];
        for (int axis = 0; axis < 3; ++axis)
          ASSERT_EQ(c[corner][axis][k], p[axis])
              << "trial " << trial << " lane " << k << " corner " << corner << " axis " << axis;
      }
  }
}

}  // namespace
}  // namespace illum
