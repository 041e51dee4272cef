#include "scene/mesh_builder.h"

#include <gtest/gtest.h>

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

TEST(MeshBuilder, VertexColoursDecodedFromSrgb) {
  TriangleMesh m = build("v 0 0 0 1 0 0.5\nv 1 0 0\nv 0 1 0 0 1 0\nf 1 2 3\n");
  ASSERT_EQ(m.vertexColors.size(), 3u);
  EXPECT_EQ(m.vertexColors[0].x, 1.0f);
  EXPECT_NEAR(m.vertexColors[0].z, 0.214041f, 1e-5);
  EXPECT_EQ(m.vertexColors[1], Vec3f(1.0f));  // missing = white
  EXPECT_EQ(m.vertexColors[2], Vec3f(0, 1, 0));
  EXPECT_TRUE(build("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").vertexColors.empty());
}

}  // namespace
}  // namespace illum
