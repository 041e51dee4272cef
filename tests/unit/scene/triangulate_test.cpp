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
// tests only reflex corners through a 2-d tree); the figure for 10^6 corners is in bench/.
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

namespace illum {
namespace {

// Exact cover, checked combinatorially: every triangle keeps the polygon's orientation (or is
// flat), and the triangles' directed edges cancel pairwise except the polygon's own edges,
// each once. The triangles' winding numbers then sum to the polygon's (1 inside, 0 outside),
// so with no negative triangle every point is covered exactly once: no overlap, no gap.
void checkExactCover(const std::vector<Vec3f>& poly, const Tris& tris) {
  const uint32_t n = uint32_t(poly.size());
  ASSERT_EQ(tris.size(), size_t(n - 2));
  std::vector<std::pair<uint32_t, uint32_t>> open;  // directed edges without their reverse
  for (const auto& t : tris) {
    const Vec3f &a = poly[t[0]], &b = poly[t[1]], &c = poly[t[2]];
    ASSERT_GE((double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x),
              0)
        << "triangle " << t[0] << " " << t[1] << " " << t[2] << " flips the orientation";
    for (int k = 0; k < 3; ++k) open.push_back({t[k], t[(k + 1) % 3]});
  }
  std::sort(open.begin(), open.end());
  auto has = [&](std::pair<uint32_t, uint32_t> e) {
    return std::binary_search(open.begin(), open.end(), e);
  };
  size_t unmatched = 0;
  for (const auto& [u, v] : open)
    if (!has({v, u})) {
      ++unmatched;
      ASSERT_EQ((u + 1) % n, v) << "edge " << u << "-" << v << " is neither shared nor a side";
    }
  EXPECT_EQ(unmatched, size_t(n));
  double total = 0;
  for (const auto& t : tris)
    total += 0.5 * cross(poly[t[1]] - poly[t[0]], poly[t[2]] - poly[t[0]]).z;
  EXPECT_NEAR(total, area2(poly), 1e-6 * area2(poly));
}

// A 4 x 4 block with T slots 3 deep cut from its top edge (5 corners per tooth, one of them
// flat on the tooth's top): the ears left once the teeth are gone are long thin triangles
// fanning along the row of 2T reflex slot bottoms. The ear search used to walk the whole
// polygon per ear and scan every reflex corner in the ears' bounding boxes: 250k corners took
// 86 s (a 2-d tree over the reflex corners and re-testing only the clipped ear's neighbours:
// 0.2 s).
TEST(Triangulate, HugeCombIsAnExactCover) {
  const int teeth = 50000;
  const double w = 4.0 / teeth;
  std::vector<Vec3f> poly = {{0, 0, 0}, {4, 0, 0}};
  for (int i = 0; i < teeth; ++i) {
    const double x = 4.0 - i * w;
    for (auto [px, py] : {std::pair{x, 4.0},
                          {x - w / 4, 4.0},
                          {x - w / 4, 1.0},
                          {x - 3 * w / 4, 1.0},
                          {x - 3 * w / 4, 4.0}})
      poly.push_back({float(px), float(py), 0});
  }
  poly.push_back({0, 4, 0});
  Tris tris;
  triangulatePolygon(poly, tris);
  checkExactCover(poly, tris);
  EXPECT_NEAR(area2(poly), 10.0, 1e-5);  // 16 minus the slots' 3 x w/2 each
  Tris again;
  triangulatePolygon(poly, again);
  EXPECT_EQ(again, tris) << "deterministic";
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// A corner written twice in a row (a side of length 0) is flat with a zero tolerance, and was
// never clipped, not even as a degenerate ear: a star whose every outer corner is doubled left
// only such corners and reflex ones, and the fallback fan overlapped itself (triangles of
// negative area). Clipping one of the pair leaves the same polygon.
TEST(Triangulate, DoubledCornersOfAStarAreAnExactCover) {
  std::vector<Vec3f> poly;
  for (int i = 0; i < 12; ++i) {
    const float a = 2 * kPi * float(i) / 12, radius = i % 2 ? 0.4f : 1.0f;
    poly.push_back({radius * std::cos(a), radius * std::sin(a), 0});
    if (i % 2 == 0) poly.push_back(poly.back());
  }
  Tris tris;
  triangulatePolygon(poly, tris);
  checkExactCover(poly, tris);
}

}  // namespace
}  // namespace illum
