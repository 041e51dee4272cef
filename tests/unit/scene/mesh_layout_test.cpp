#include "scene/mesh_layout.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include "core/hash.h"

namespace illum {
namespace {

// An n x n grid of quads (two triangles each) whose vertices and triangles are listed in a
// scrambled order, as scans and exports often are; every per-triangle array holds values that
// identify its triangle.
TriangleMesh scrambledGrid(int n) {
  const int side = n + 1, vertices = side * side;
  std::vector<uint32_t> slot(static_cast<size_t>(vertices));
  for (int i = 0; i < vertices; ++i) slot[size_t(i)] = uint32_t(i);
  std::sort(slot.begin(), slot.end(), [](uint32_t a, uint32_t b) {
    return std::pair(hashValues(a, 7u), a) < std::pair(hashValues(b, 7u), b);
  });
  TriangleMesh m;
  m.positions.resize(size_t(vertices));
  m.vertexColors.resize(size_t(vertices));
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const uint32_t s = slot[size_t(y * side + x)];
      m.positions[s] = Vec3f(float(x), float(y), float((x * y) % 3));
      m.vertexColors[s] = Vec3f(float(x) / float(n), float(y) / float(n), 0.5f);
    }
  std::vector<std::array<uint32_t, 3>> tris;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const uint32_t a = slot[size_t(y * side + x)], b = slot[size_t(y * side + x + 1)],
                     c = slot[size_t((y + 1) * side + x + 1)], d = slot[size_t((y + 1) * side + x)];
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  std::sort(tris.begin(), tris.end(), [](const auto& p, const auto& q) {
    return hashValues(p[0], p[1], p[2]) < hashValues(q[0], q[1], q[2]);
  });
  for (size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      m.indices.push_back(tris[t][size_t(k)]);
      m.normalIndices.push_back(t % 5 == 0 ? -1 : int32_t(t % 11));
      m.texcoordIndices.push_back(int32_t(3 * t + size_t(k)));
    }
    m.materialIds.push_back(uint32_t(t % 4));
    m.faceIds.push_back(uint32_t(t));  // unique: names the triangle below
    m.objectIds.push_back(uint32_t(t % 3));
  }
  m.positions.shrink_to_fit();
  return m;
}

// Everything a triangle carries, with its corners in order (so its winding).
using TriangleRecord = std::tuple<std::array<float, 9>, std::array<float, 9>,
                                  std::array<int32_t, 6>, uint32_t, uint32_t>;
std::map<uint32_t, TriangleRecord> triangles(const TriangleMesh& m) {
  std::map<uint32_t, TriangleRecord> out;
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    TriangleRecord r;
    for (int k = 0; k < 3; ++k) {
      const Vec3f& p = m.positions[m.indices[3 * t + size_t(k)]];
      const Vec3f& c = m.vertexColors[m.indices[3 * t + size_t(k)]];
      for (int j = 0; j < 3; ++j) {
        std::get<0>(r)[size_t(3 * k + j)] = p[j];
        std::get<1>(r)[size_t(3 * k + j)] = c[j];
      }
      std::get<2>(r)[size_t(k)] = m.normalIndices[3 * t + size_t(k)];
      std::get<2>(r)[size_t(3 + k)] = m.texcoordIndices[3 * t + size_t(k)];
    }
    std::get<3>(r) = m.materialIds[t];
    std::get<4>(r) = m.objectIds[t];
    out[m.faceIds[t]] = r;
  }
  return out;
}

// Mean distance between the centroids of triangles listed one after the other.
double meanStep(const TriangleMesh& m) {
  auto centroid = [&](size_t t) {
    return (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] +
            m.positions[m.indices[3 * t + 2]]) /
           3.0f;
  };
  double sum = 0;
  for (size_t t = 1; t < m.triangleCount(); ++t) sum += length(centroid(t) - centroid(t - 1));
  return sum / double(m.triangleCount() - 1);
}

TEST(MeshLayout, SameTrianglesWithTheirAttributesInSpatialOrder) {
  const TriangleMesh before = scrambledGrid(200);
  TriangleMesh after = before;
  ASSERT_TRUE(orderForLocality(after, 1000));
  ASSERT_EQ(after.triangleCount(), before.triangleCount());
  ASSERT_EQ(after.positions.size(), before.positions.size());
  EXPECT_EQ(triangles(after), triangles(before));
  // The vertices are a permutation of the old ones.
  auto sortedPositions = [](std::vector<Vec3f> p) {
    std::sort(p.begin(), p.end(), [](const Vec3f& a, const Vec3f& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    return p;
  };
  EXPECT_EQ(sortedPositions(after.positions), sortedPositions(before.positions));
  EXPECT_GT(after.positions.capacity(), after.positions.size());  // Embree's spare element
  // Neighbours in memory are neighbours in space: scrambled, consecutive triangles are about
  // a third of the grid apart; ordered, a few cells.
  EXPECT_GT(meanStep(before), 50.0);
  EXPECT_LT(meanStep(after), 3.0);
}

TEST(MeshLayout, TheOrderDoesNotDependOnTheThreadCount) {
  const TriangleMesh before = scrambledGrid(150);
  TriangleMesh one = before, three = before;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    orderForLocality(one, 1000);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 3);
    orderForLocality(three, 1000);
  }
  EXPECT_EQ(one.indices, three.indices);
  EXPECT_EQ(one.positions, three.positions);
  EXPECT_EQ(one.faceIds, three.faceIds);
  // Ordering an ordered mesh again changes nothing.
  TriangleMesh again = one;
  orderForLocality(again, 1000);
  EXPECT_EQ(again.indices, one.indices);
  EXPECT_EQ(again.positions, one.positions);
}

TEST(MeshLayout, SmallMeshesAndDroppedArraysAreLeftAlone) {
  const TriangleMesh before = scrambledGrid(20);  // 800 triangles
  TriangleMesh m = before;
  EXPECT_FALSE(orderForLocality(m));  // below kLayoutMinTriangles
  EXPECT_EQ(m.indices, before.indices);
  EXPECT_EQ(m.positions, before.positions);
  // A render drops the arrays it does not read (app/scene_setup.cpp): they stay empty.
  m.texcoordIndices.clear();
  m.faceIds.clear();
  m.objectIds.clear();
  m.vertexColors.clear();
  ASSERT_TRUE(orderForLocality(m, 100));
  EXPECT_TRUE(m.texcoordIndices.empty());
  EXPECT_TRUE(m.faceIds.empty());
  EXPECT_TRUE(m.objectIds.empty());
  EXPECT_TRUE(m.vertexColors.empty());
  EXPECT_EQ(m.materialIds.size(), m.triangleCount());
  EXPECT_EQ(m.normalIndices.size(), 3 * m.triangleCount());
  // Arrays of one value (no normals, one material) are the same in any order.
  TriangleMesh uniform = before;
  std::fill(uniform.normalIndices.begin(), uniform.normalIndices.end(), -1);
  std::fill(uniform.materialIds.begin(), uniform.materialIds.end(), 5u);
  ASSERT_TRUE(orderForLocality(uniform, 100));
  EXPECT_EQ(uniform.normalIndices, std::vector<int32_t>(3 * before.triangleCount(), -1));
  EXPECT_EQ(uniform.materialIds, std::vector<uint32_t>(before.triangleCount(), 5u));
  EXPECT_NE(uniform.faceIds, before.faceIds);  // the triangles did move
}

// Positions out of range (the render rejects them after the layout, app/scene_setup.cpp) are
// put somewhere, never read as an undefined conversion: the triangles are all still there.
TEST(MeshLayout, InfiniteAndNanPositionsStillGiveAPermutation) {
  const TriangleMesh before = scrambledGrid(40);
  TriangleMesh m = before;
  m.positions[3].x = INFINITY;
  m.positions[7].y = NAN;
  const TriangleMesh odd = m;
  ASSERT_TRUE(orderForLocality(m, 100));
  std::vector<uint32_t> faces = m.faceIds, oddFaces = odd.faceIds;
  std::sort(faces.begin(), faces.end());
  std::sort(oddFaces.begin(), oddFaces.end());
  EXPECT_EQ(faces, oddFaces);
  EXPECT_EQ(std::count_if(m.positions.begin(), m.positions.end(),
                          [](const Vec3f& p) { return std::isinf(p.x); }),
            1);
  EXPECT_EQ(std::count_if(m.positions.begin(), m.positions.end(),
                          [](const Vec3f& p) { return std::isnan(p.y); }),
            1);
  EXPECT_EQ(m.positions.size(), odd.positions.size());
}

}  // namespace
}  // namespace illum
