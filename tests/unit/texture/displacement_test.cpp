// Displacement (src/texture/displacement.h, obj-mtl-spec.md §2.9 `disp`).
#include "texture/displacement.h"

#include <gtest/gtest.h>

#include <map>
#include <utility>

namespace illum {
namespace {

// A flat quad z = 0 in [0,1]², two triangles, normals +Z, uvs = xy.
TriangleMesh quad() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}};
  m.texcoords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.normalIndices = {0, 0, 0, 0, 0, 0};
  m.texcoordIndices = {0, 1, 2, 0, 2, 3};
  m.materialIds = {1, 1};
  m.faceIds = {0, 0};
  return m;
}

// A closed octahedron (8 faces), faceted (no vn), with per-face uvs (seams everywhere).
TriangleMesh octahedron() {
  TriangleMesh m;
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                            {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int t = 0; t < 8; ++t) {
    for (int k = 0; k < 3; ++k) {
      m.indices.push_back(f[t][k]);
      m.normalIndices.push_back(-1);
      m.texcoords.push_back({float(k == 1), float(k == 2), 0});
      m.texcoordIndices.push_back(int32_t(m.texcoords.size() - 1));
    }
    m.materialIds.push_back(0);
    m.faceIds.push_back(uint32_t(t));
  }
  return m;
}

std::map<std::pair<uint32_t, uint32_t>, int> edgeUse(const TriangleMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> use;
  for (size_t t = 0; t < m.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      ++use[{std::min(a, b), std::max(a, b)}];
    }
  return use;
}

TEST(Displacement, ConstantHeightMovesFlatQuadExactly) {
  Diagnostics diag;
  std::vector<MaterialDisplacement> mats(2);
  mats[1].enabled = true;
  DisplacementStats stats;
  TriangleMesh out = displaceMesh(
      quad(), mats, [](uint32_t, const Vec3f&, const Vec3f&, const Vec3f&) { return 0.25f; }, diag,
      kDisplacementDefaultMaxTriangles, &stats);
  EXPECT_EQ(stats.segments, kDisplacementBaseSegments);
  EXPECT_EQ(out.triangleCount(), 2u * 8u * 8u);
  for (uint32_t i : out.indices) EXPECT_EQ(out.positions[i].z, 0.25f);
  for (size_t t = 0; t < out.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      Vec3f n = out.normals[size_t(out.normalIndices[3 * t + k])];
      EXPECT_NEAR(n.z, 1.0f, 1e-6f);
      // Texcoords stay the interpolated xy.
      Vec3f uv = out.texcoords[size_t(out.texcoordIndices[3 * t + k])];
      Vec3f p = out.positions[out.indices[3 * t + k]];
      EXPECT_NEAR(uv.x, p.x, 1e-6f);
      EXPECT_NEAR(uv.y, p.y, 1e-6f);
    }
  EXPECT_EQ(diag.warningCount(), 0u);
  // The diagonal shared by the two triangles has no T-junctions: every interior edge is used
  // twice, boundary edges once.
  int boundary = 0;
  for (auto& [e, n] : edgeUse(out)) {
    EXPECT_LE(n, 2);
    if (n == 1) ++boundary;
  }
  EXPECT_EQ(boundary, 4 * 8);
}

TEST(Displacement, HeightFieldAndScaleAndRate) {
  Diagnostics diag;
  std::vector<MaterialDisplacement> mats(2);
  mats[1] = {true, 2.0f, 0.5f};  // scale 2, -s w 0.5 → 4 segments
  TriangleMesh out = displaceMesh(
      quad(), mats, [](uint32_t, const Vec3f& uv, const Vec3f&, const Vec3f&) { return uv.x; },
      diag);
  EXPECT_EQ(out.triangleCount(), 2u * 4u * 4u);
  for (uint32_t i : out.indices) EXPECT_NEAR(out.positions[i].z, 2.0f * out.positions[i].x, 1e-6f);
  // The normal of the slope z = 2x tilts toward −x.
  size_t mid = out.triangleCount() / 4;
  Vec3f n = out.normals[size_t(out.normalIndices[3 * mid])];
  EXPECT_LT(n.x, -0.5f);
  EXPECT_EQ(displacementSegments(1.0f), 8);
  EXPECT_EQ(displacementSegments(0.0f), 1);
  EXPECT_EQ(displacementSegments(1e9f), kDisplacementMaxSegments);
}

TEST(Displacement, ClosedMeshStaysWatertight) {
  Diagnostics diag;
  std::vector<MaterialDisplacement> mats(1);
  mats[0] = {true, 0.3f, 0.75f};
  // A height that differs per face uv (uv seams on every edge): positions must still be shared.
  TriangleMesh out = displaceMesh(
      octahedron(), mats,
      [](uint32_t, const Vec3f& uv, const Vec3f&, const Vec3f&) { return uv.x + 2 * uv.y; }, diag);
  EXPECT_EQ(out.triangleCount(), 8u * 6u * 6u);
  for (auto& [e, n] : edgeUse(out)) EXPECT_EQ(n, 2) << e.first << "-" << e.second;
}

TEST(Displacement, TriangleCapIsHonouredWithAWarning) {
  Diagnostics diag;
  std::vector<MaterialDisplacement> mats(1);
  mats[0] = {true, 1.0f, 1000.0f};  // absurd rate
  DisplacementStats stats;
  TriangleMesh out = displaceMesh(
      octahedron(), mats, [](uint32_t, const Vec3f&, const Vec3f&, const Vec3f&) { return 0.1f; },
      diag, 1000, &stats);
  EXPECT_LE(out.triangleCount(), 1000u);
  EXPECT_TRUE(stats.capped);
  EXPECT_EQ(stats.segments, 11);  // floor(sqrt(1000 / 8))
  EXPECT_EQ(diag.warningCount(), 1u);
  for (auto& [e, n] : edgeUse(out)) EXPECT_EQ(n, 2);
}

TEST(Displacement, UnaffectedTrianglesAreKept) {
  Diagnostics diag;
  TriangleMesh in = quad();
  in.materialIds = {1, 0};     // only the first triangle is displaced
  in.texcoordIndices[3] = -1;  // and a face without vt is never displaced
  std::vector<MaterialDisplacement> mats(2);
  mats[0].enabled = true;
  mats[1].enabled = true;
  DisplacementStats stats;
  TriangleMesh out = displaceMesh(
      in, mats, [](uint32_t, const Vec3f&, const Vec3f&, const Vec3f&) { return 1.0f; }, diag,
      kDisplacementDefaultMaxTriangles, &stats);
  EXPECT_EQ(stats.trianglesDisplaced, 1u);
  EXPECT_EQ(out.triangleCount(), 64u + 1u);
  EXPECT_EQ(out.materialIds.back(), 0u);
  EXPECT_EQ(out.texcoordIndices[3 * 64], -1);
  // No displaced materials: the mesh is returned unchanged.
  TriangleMesh same = displaceMesh(quad(), {}, nullptr, diag);
  EXPECT_EQ(same.indices, quad().indices);
  EXPECT_EQ(same.positions, quad().positions);
}

}  // namespace
}  // namespace illum
