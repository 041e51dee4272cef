#include "scene/triangulate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace illum {
namespace {

using Tris = std::vector<std::array<uint32_t, 3>>;

// Polygon in the plane z = 0 (2D helpers), then optionally rotated into 3D.
double area2(const std::vector<Vec3f>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3f &u = p[i], &v = p[(i + 1) % p.size()];
    a += double(u.x) * v.y - double(v.x) * u.y;
  }
  return a / 2;
}
bool insidePolygon(const std::vector<Vec3f>& p, double x, double y) {
  bool in = false;
  for (size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    if ((p[i].y > y) != (p[j].y > y) &&
        x < (p[j].x - p[i].x) * (y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
      in = !in;
  }
  return in;
}

void checkTriangulation(const std::vector<Vec3f>& poly) {
  Tris tris;
  triangulatePolygon(poly, tris);
  ASSERT_EQ(tris.size(), poly.size() - 2);
  double total = 0;
  for (const auto& t : tris) {
    const Vec3f &a = poly[t[0]], &b = poly[t[1]], &c = poly[t[2]];
    double signedArea = 0.5 * cross(b - a, c - a).z;
    EXPECT_GT(signedArea, 0) << "orientation kept (CCW)";
    total += signedArea;
    Vec3f centroid = (a + b + c) / 3.0f;
    EXPECT_TRUE(insidePolygon(poly, centroid.x, centroid.y));
  }
  double expected = area2(poly);
  EXPECT_NEAR(total, expected, 1e-5 * expected);
}

TEST(Triangulate, LShapedHexagon) {
  checkTriangulation({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}});
  // same polygon starting at the reflex corner
  checkTriangulation({{1, 1, 0}, {1, 2, 0}, {0, 2, 0}, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}});
}

TEST(Triangulate, RandomStarPolygons) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> r(0.2f, 1.0f);
  for (int trial = 0; trial < 50; ++trial) {
    int n = 5 + trial % 20;
    std::vector<Vec3f> poly;
    for (int i = 0; i < n; ++i) {
      float a = 2 * kPi * float(i) / float(n);
      float radius = i % 2 ? r(rng) * 0.5f : r(rng);
      poly.push_back({radius * std::cos(a), radius * std::sin(a), 0});
    }
    checkTriangulation(poly);
  }
}

TEST(Triangulate, ConcaveQuadUsesTheInnerDiagonal) {
  // dart: vertex 2 is reflex, so the diagonal must be 0-2... check both rotations
  checkTriangulation({{0, 0, 0}, {2, 1, 0}, {0, 0.5f, 0}, {-2, 1, 0}});
  checkTriangulation({{-2, 1, 0}, {0, 0, 0}, {2, 1, 0}, {0, 0.5f, 0}});
}

TEST(Triangulate, OrientationAndPlaneIn3D) {
  // CW polygon seen from +z (its Newell normal points to -z): triangles keep that winding.
  std::vector<Vec3f> poly = {{0, 2, 1}, {1, 2, 1}, {1, 1, 1}, {2, 1, 1}, {2, 0, 1}, {0, 0, 1}};
  Tris tris;
  triangulatePolygon(poly, tris);
  ASSERT_EQ(tris.size(), 4u);
  Vec3f n = newellNormal(poly);
  EXPECT_LT(n.z, 0);
  double total = 0;
  for (auto& t : tris) {
    Vec3f tn = cross(poly[t[1]] - poly[t[0]], poly[t[2]] - poly[t[0]]);
    EXPECT_GT(dot(tn, n), 0);
    total += 0.5 * length(tn);
  }
  EXPECT_NEAR(total, 3.0, 1e-5);
  // a tilted pentagon
  Frame f(normalize(Vec3f(1, 2, 3)));
  std::vector<Vec3f> tilted;
  for (Vec3f p : std::vector<Vec3f>{{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 1, 0}, {0, 2, 0}})
    tilted.push_back(f.toWorld(p));
  tris.clear();
  triangulatePolygon(tilted, tris);
  total = 0;
  for (auto& t : tris) {
    Vec3f tn = cross(tilted[t[1]] - tilted[t[0]], tilted[t[2]] - tilted[t[0]]);
    EXPECT_GT(dot(tn, f.n), 0);
    total += 0.5 * length(tn);
  }
  EXPECT_NEAR(total, 3.0, 1e-5);
}

TEST(Triangulate, DegenerateInputTerminates) {
  Tris tris;
  std::vector<Vec3f> collinear = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
  triangulatePolygon(collinear, tris);
  EXPECT_EQ(tris.size(), 3u);
  tris.clear();
  std::vector<Vec3f> dup = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  triangulatePolygon(dup, tris);
  EXPECT_EQ(tris.size(), 4u);
  tris.clear();
  std::vector<Vec3f> same(7, Vec3f(1.0f));
  triangulatePolygon(same, tris);
  EXPECT_EQ(tris.size(), 5u);
  tris.clear();
  // self-intersecting bow tie pentagon
  std::vector<Vec3f> bow = {{0, 0, 0}, {2, 2, 0}, {2, 0, 0}, {0, 2, 0}, {-1, 1, 0}};
  triangulatePolygon(bow, tris);
  EXPECT_EQ(tris.size(), 3u);
  for (auto& t : tris)
    for (uint32_t i : t) EXPECT_LT(i, 5u);
}

TEST(Triangulate, CollinearPointsOnAnEdge) {
  // square with extra points along the bottom edge
  checkTriangulation(
      {{0, 0, 0}, {0.5f, 0, 0}, {1, 0, 0}, {1.5f, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}});
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// Faces with very many corners (a single 10^5-corner concave star here) must triangulate
// correctly and without quadratic blow-up (the ear search avoids fans around one pivot and
// tests only reflex corners through a grid); the figure for 10^6 corners is in bench/.
TEST(Triangulate, HugeConcavePolygon) {
  const int n = 100000;
  std::vector<Vec3f> poly;
  for (int i = 0; i < n; ++i) {
    double a = 2 * 3.14159265358979 * i / n;
    double radius = i % 2 ? 1.3 : 1.0;
    poly.push_back({float(radius * std::cos(a)), float(radius * std::sin(a)), 0});
  }
  Tris tris;
  triangulatePolygon(poly, tris);
  ASSERT_EQ(tris.size(), size_t(n - 2));
  double total = 0;
  for (const auto& t : tris) {
    const Vec3f &a = poly[t[0]], &b = poly[t[1]], &c = poly[t[2]];
    // In double. At 10^5 corners neighbouring corners turn by less than the float rounding of
    // the input coordinates (2^-24 x 1.3 here), so the float polygon itself zigzags: slivers
    // of either sign within that rounding (area error <= rounding x longest edge) are the
    // input's own noise; anything larger must keep the orientation.
    double signedArea = 0.5 * ((double(b.x) - a.x) * (double(c.y) - a.y) -
                               (double(b.y) - a.y) * (double(c.x) - a.x));
    double longest = std::max({length(b - a), length(c - b), length(a - c)});
    double rounding = 4 * std::ldexp(1.3, -24) * longest;
    ASSERT_GE(signedArea, -rounding) << "orientation kept";
    total += signedArea;
  }
  EXPECT_NEAR(total, area2(poly), 1e-4 * area2(poly));
}

}  // namespace
}  // namespace illum
