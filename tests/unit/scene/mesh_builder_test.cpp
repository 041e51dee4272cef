#include "scene/mesh_builder.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "scene/obj_parser.h"

namespace illum {
namespace {

TriangleMesh build(std::string_view text) {
  Diagnostics d;
  ObjData o = parseObjText(text, "t.obj", d, 1);
  return buildTriangleMesh(o, {});
}

Vec3f cornerNormal(const TriangleMesh& m, size_t tri, uint32_t position) {
  for (int j = 0; j < 3; ++j)
    if (m.indices[tri * 3 + size_t(j)] == position) {
      int32_t n = m.normalIndices[tri * 3 + size_t(j)];
      return n < 0 ? Vec3f(-9.0f) : m.normals[size_t(n)];
    }
  return Vec3f(-7.0f);
}

// Two unit squares meeting at the edge x = 1 (positions 2 and 3) at a 90 degree angle.
const char* kHinge = "v 0 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv 2 0 -1\nv 2 1 -1\n";

TEST(MeshBuilder, SmoothingOffIsFaceted) {
  TriangleMesh m = build(std::string(kHinge) + "s off\nf 1 3 4 2\nf 3 5 6 4\n");
  ASSERT_EQ(m.triangleCount(), 4u);
  for (int32_t n : m.normalIndices) EXPECT_EQ(n, -1);
  EXPECT_TRUE(m.normals.empty());
}

TEST(MeshBuilder, SameGroupSharesNormalsAtTheEdge) {
  TriangleMesh m = build(std::string(kHinge) + "s 1\nf 1 3 4 2\nf 3 5 6 4\n");
  Vec3f a = cornerNormal(m, 0, 2), b = cornerNormal(m, 2, 2);
  EXPECT_EQ(a, b);
  EXPECT_NEAR(length(a), 1.0f, 1e-6);
  // between (0,0,1) and (1/sqrt2, 0, 1/sqrt2)-ish facet normals
  EXPECT_GT(a.x, 0.1f);
  EXPECT_GT(a.z, 0.1f);
  // a corner away from the edge keeps its facet normal
  Vec3f c = cornerNormal(m, 0, 0);
  EXPECT_NEAR(c.z, 1.0f, 1e-6);
}

TEST(MeshBuilder, DifferentGroupsCrease) {
  TriangleMesh m = build(std::string(kHinge) + "s 1\nf 1 3 4 2\ns 2\nf 3 5 6 4\n");
  Vec3f a = cornerNormal(m, 0, 2), b = cornerNormal(m, 2, 2);
  EXPECT_NEAR(a.z, 1.0f, 1e-6);
  EXPECT_NEAR(b.x, std::sqrt(0.5f), 1e-5);
  EXPECT_NE(a, b);
}

TEST(MeshBuilder, ExplicitNormalsWinAndAreNormalised) {
  TriangleMesh m = build(std::string(kHinge) +
                         "vn 0 0 5\nvn 0 0 0\ns 1\nf 1//1 3//1 4//1 2//1\nf 3//2 5//2 6//2\n"
                         "f 3 6 4\n");
  ASSERT_GE(m.normals.size(), 2u);
  EXPECT_EQ(m.normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(m.normalIndices[0], 0);
  EXPECT_EQ(m.normalIndices[6], -1);  // zero-length vn
  // the third face (no vn, s 1) gets a generated normal appended after the given ones
  EXPECT_GE(m.normalIndices[9], 2);
}

TEST(MeshBuilder, IndicesMaterialsFacesAndBounds) {
  Diagnostics d;
  ObjData o = parseObjText(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\nvt 0 0\nvt 1 1\n"
      "f 1/1 2/2 3/1 4/2\nusemtl b\nf 1 2 3\nusemtl a\nf 2 3 4\n",
      "t.obj", d, 1);
  MeshBuildOptions opt;
  opt.materialMap = {7, 3};  // b -> 7, a -> 3
  Bounds3f bounds;
  TriangleMesh m = buildTriangleMesh(o, opt, &bounds);
  ASSERT_EQ(m.triangleCount(), 4u);
  EXPECT_EQ(m.materialIds, (std::vector<uint32_t>{0, 0, 7, 3}));
  EXPECT_EQ(m.faceIds, (std::vector<uint32_t>{0, 0, 1, 2}));
  EXPECT_EQ(m.texcoordIndices[0], 0);
  EXPECT_EQ(m.texcoordIndices[1], 1);
  EXPECT_EQ(m.texcoordIndices[6], -1);
  EXPECT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(bounds.hi, Vec3f(1, 1, 0));  // the unreferenced vertex 5 is not included
  EXPECT_EQ(bounds.lo, Vec3f(0, 0, 0));
}

// Plain triangles take their bounds after the faces, in vertex order (mesh_builder.cpp); the
// result must be that of every referenced vertex, whichever kind of face references it.
TEST(MeshBuilder, BoundsOfPlainTrianglesCoverExactlyTheirVertices) {
  Diagnostics d;
  Bounds3f b;
  buildTriangleMesh(parseObjText("v 0 0 0\nv 9 9 9\nv 1 0 0\nv 0 -2 0\nv 0 1 3\n"
                                 "f 1 3 5\nf 1 4 3\n",
                                 "t.obj", d, 1),
                    {}, &b);
  EXPECT_EQ(b.lo, Vec3f(0, -2, 0));
  EXPECT_EQ(b.hi, Vec3f(1, 1, 3));  // vertex 2 is not referenced
  // Mixed: a triangle with normals (gathered as it goes) and plain ones (gathered after).
  buildTriangleMesh(parseObjText("v -4 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 7\nv 9 9 9\nvn 0 0 1\n"
                                 "f 1//1 2//1 3//1\nf 2 3 4\n",
                                 "t.obj", d, 1),
                    {}, &b);
  EXPECT_EQ(b.lo, Vec3f(-4, 0, 0));
  EXPECT_EQ(b.hi, Vec3f(1, 1, 7));
}

TEST(MeshBuilder, VertexColoursDecodedFromSrgb) {
  TriangleMesh m = build("v 0 0 0 1 0 0.5\nv 1 0 0\nv 0 1 0 0 1 0\nf 1 2 3\n");
  ASSERT_EQ(m.vertexColors.size(), 3u);
  EXPECT_EQ(m.vertexColors[0].x, 1.0f);
  EXPECT_NEAR(m.vertexColors[0].z, 0.214041f, 1e-5);
  EXPECT_EQ(m.vertexColors[1], Vec3f(1.0f));  // missing = white
  EXPECT_EQ(m.vertexColors[2], Vec3f(0, 1, 0));
  EXPECT_TRUE(build("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").vertexColors.empty());
}

void expectSameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.texcoords, b.texcoords);
  EXPECT_EQ(a.vertexColors, b.vertexColors);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.normalIndices, b.normalIndices);
  EXPECT_EQ(a.texcoordIndices, b.texcoordIndices);
  EXPECT_EQ(a.materialIds, b.materialIds);
  EXPECT_EQ(a.faceIds, b.faceIds);
}

void expectReleased(const ObjData& o) {
  EXPECT_TRUE(o.positions.empty() && o.weights.empty() && o.vertexColors.empty() &&
              o.hasVertexColor.empty() && o.texcoords.empty() && o.normals.empty());
  EXPECT_TRUE(o.corners.empty() && o.faces.empty() && o.pointIndices.empty());
}

// A grid of quads and triangles with several blocks' worth of faces (the releasing build
// returns memory 16384 faces at a time): smoothing groups, vt/vn on some faces, vertex
// colours, materials and polylines between the faces.
std::string bigGrid() {
  const int n = 260;
  std::string t;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      t += (x + y) % 7 == 0 ? fmt::format("v {} {} {} 0.5 0.25 1\n", x, y, (x * y) % 5)
                            : fmt::format("v {} {} {}\n", x, y, (x * y) % 5);
  t += "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 0\nvn 1 0 0\n";
  for (int y = 0; y + 1 < n; ++y) {
    t += y % 3 == 0 ? "s 1\nusemtl a\n" : y % 3 == 1 ? "s off\n" : "s 2\nusemtl b\n";
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x + 1, b = a + 1, c = a + n + 1, d = a + n;
      if (x % 5 == 0)
        t += fmt::format("f {}/1/1 {}/2/2 {}/3/3\nf {}/1/3 {}/3/1 {}/2/1\n", a, b, c, a, c, d);
      else if (x % 5 == 1)
        t += fmt::format("f {} {} {}\nf {} {} {}\n", a, b, c, a, c, d);
      else
        t += fmt::format("f {} {} {} {}\n", a, b, c, d);
      if (x % 97 == 0) t += fmt::format("l {} {} {}\n", a, b, c);
    }
  }
  return t;
}

TEST(MeshBuilder, ReleasingBuildMakesTheSameMeshAndReleasesTheObj) {
  Diagnostics d;
  const ObjData parsed = parseObjText(bigGrid(), "t.obj", d, 1);
  ASSERT_GT(parsed.faces.size(), 4u << 14);
  MeshBuildOptions opt;
  opt.materialMap = {1, 2};
  Bounds3f b1, b2;
  const TriangleMesh kept = buildTriangleMesh(parsed, opt, &b1);
  ObjData o = parsed;
  const TriangleMesh released = buildTriangleMeshReleasing(o, opt, &b2);
  expectSameMesh(kept, released);
  EXPECT_EQ(b1.lo, b2.lo);
  EXPECT_EQ(b1.hi, b2.hi);
  expectReleased(o);
  EXPECT_EQ(o.materialNames, parsed.materialNames);
  EXPECT_EQ(o.lines.size(), parsed.lines.size());
  EXPECT_GE(released.positions.capacity(), released.positions.size() + 1);  // Embree's spare
}

TEST(MeshBuilder, ReleasingBuildWithFacesOutOfCornerOrder) {
  Diagnostics d;
  ObjData o = parseObjText(bigGrid(), "t.obj", d, 1);
  // Later faces first: the corners cannot be released as the faces go.
  std::reverse(o.faces.begin(), o.faces.end());
  o.positions.shrink_to_fit();  // no spare element: the positions are copied
  const TriangleMesh kept = buildTriangleMesh(o, {});
  const TriangleMesh released = buildTriangleMeshReleasing(o, {});
  expectSameMesh(kept, released);
  expectReleased(o);
  EXPECT_GE(released.positions.capacity(), released.positions.size() + 1);
}

}  // namespace
}  // namespace illum
