// Free-form surfaces (obj-mtl-spec.md §1.5-1.7, §1.11): the bases against their closed forms,
// the evaluation through the loader, trimming, validation messages and the index plumbing.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "scene/freeform_basis.h"
#include "scene/freeform_surfaces.h"
#include "scene/freeform_tessellation.h"
#include "scene/model.h"
#include "scene/obj_parser.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using freeform::Basis;
using freeform::CurveType;
using test::hasWarning;

Basis basis(CurveType type, int degree, std::vector<double> parms) {
  Basis b;
  b.type = type;
  b.degree = degree;
  b.parms = std::move(parms);
  b.setStandardMatrix();
  return b;
}

// Whether the mesh has a vertex within 1e-6 of q.
bool hasVertex(const TriangleMesh& mesh, Vec3f q) {
  for (const Vec3f& p : mesh.positions)
    if (length(p - q) < 1e-6f) return true;
  return false;
}

double bernstein(int n, int i, double t) {
  double c = 1;
  for (int k = 1; k <= i; ++k) c = c * (n - i + k) / k;
  return c * std::pow(t, i) * std::pow(1 - t, n - i);
}

TEST(FreeFormBasis, BezierIsBernsteinOnEachSegmentOfTheGlobalParameter) {
  // Two cubic segments over parm 0 2 5: segment 1 starts at control point 3 (step = degree).
  const Basis b = basis(CurveType::Bezier, 3, {0, 2, 5});
  EXPECT_EQ(b.controlPoints(), 7);
  double N[4], dN[4];
  EXPECT_EQ(b.evaluate(1.0, N, dN), 0);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(N[i], bernstein(3, i, 0.5), 1e-12);
  EXPECT_EQ(b.evaluate(3.5, N, dN), 3);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(N[i], bernstein(3, i, 0.5), 1e-12);
  // d/dtau = d/dt / segment length, checked against a central difference.
  double Np[4], Nm[4], unused[4];
  b.evaluate(3.5 + 1e-6, Np, unused);
  b.evaluate(3.5 - 1e-6, Nm, unused);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(dN[i], (Np[i] - Nm[i]) / 2e-6, 1e-6);
  // The end of the range uses the last segment at t = 1.
  EXPECT_EQ(b.evaluate(5.0, N, dN), 3);
  EXPECT_NEAR(N[3], 1.0, 1e-12);
}

TEST(FreeFormBasis, ABmatrixWithTheBernsteinMatrixIsTheBezierBasis) {
  // §1.6's first example: cstype bmatrix, deg 3, step 3 and the Bernstein matrix.
  Basis m;
  m.type = CurveType::BMatrix;
  m.degree = 3;
  m.step = 3;
  m.matrix = {1, -3, 3, -1, 0, 3, -6, 3, 0, 0, 3, -3, 0, 0, 0, 1};
  m.parms = {0, 1};
  const Basis z = basis(CurveType::Bezier, 3, {0, 1});
  for (double t : {0.0, 0.1, 0.37, 0.5, 0.99, 1.0}) {
    double a[4], da[4], b[4], db[4];
    m.evaluate(t, a, da);
    z.evaluate(t, b, db);
    for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(a[i], b[i]);
  }
}

TEST(FreeFormBasis, BsplineBasisSumsToOneAndEndsOnItsLastPointWhenClamped) {
  // Clamped quadratic with an inner double knot: 0 0 0 1 2 2 3 3 3 (6 points).
  const Basis b = basis(CurveType::BSpline, 2, {0, 0, 0, 1, 2, 2, 3, 3, 3});
  EXPECT_EQ(b.controlPoints(), 6);
  EXPECT_EQ(b.check(0, 3), "");
  for (double t = 0; t <= 3.0; t += 0.125) {
    double N[3], dN[3];
    b.evaluate(t, N, dN);
    EXPECT_NEAR(N[0] + N[1] + N[2], 1.0, 1e-12) << t;
    EXPECT_NEAR(dN[0] + dN[1] + dN[2], 0.0, 1e-9) << t;
  }
  // At the window's end the half-open spans would give 0 everywhere: the last span is used.
  double N[3], dN[3];
  EXPECT_EQ(b.evaluate(3.0, N, dN), 3);
  EXPECT_NEAR(N[2], 1.0, 1e-12);
  // The uniform cubic B-spline at a knot: 1/6, 2/3, 1/6 (the bmatrix row sums of §1.11.5).
  const Basis u = basis(CurveType::BSpline, 3, {-3, -2, -1, 0, 1, 2, 3, 4});
  double M[4], dM[4];
  EXPECT_EQ(u.evaluate(0.0, M, dM), 0);
  EXPECT_NEAR(M[0], 1.0 / 6, 1e-12);
  EXPECT_NEAR(M[1], 2.0 / 3, 1e-12);
  EXPECT_NEAR(M[2], 1.0 / 6, 1e-12);
  EXPECT_NEAR(M[3], 0.0, 1e-12);
}

TEST(FreeFormBasis, CardinalInterpolatesItsInnerPointsAndTaylorIsThePowerBasis) {
  const Basis c = basis(CurveType::Cardinal, 3, {0, 1, 2});  // 5 points, 2 segments
  EXPECT_EQ(c.controlPoints(), 5);
  double N[4], dN[4];
  EXPECT_EQ(c.evaluate(1.0, N, dN), 1);  // segment 1 starts at point 2 of its window
  EXPECT_NEAR(N[1], 1.0, 1e-12);
  EXPECT_NEAR(N[0] + N[2] + N[3], 0.0, 1e-12);
  const Basis t = basis(CurveType::Taylor, 4, {0, 2});  // §1.7 example 1: 5 coefficients
  EXPECT_EQ(t.controlPoints(), 5);
  double P[5], dP[5];
  t.evaluate(0.5, P, dP);  // local t = 0.25
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(P[i], std::pow(0.25, i), 1e-12);
}

TEST(FreeFormBasis, InvalidKnotsAndCountsAreToldApart) {
  EXPECT_NE(basis(CurveType::BSpline, 2, {0, 0, 0, 1}).check(0, 1).find("knot(s) for degree 2"),
            std::string::npos);
  EXPECT_NE(basis(CurveType::BSpline, 1, {0, 1, 0.5, 2}).check(0.5, 1).find("decrease"),
            std::string::npos);
  // §1.7's example with six copies of -2: an empty window.
  EXPECT_NE(basis(CurveType::BSpline, 2, {-2, -2, -2, -2, -2, -2}).check(-2, 2), "");
  EXPECT_NE(basis(CurveType::Bezier, 3, {0, 1}).check(0, 2).find("leaves the basis' domain"),
            std::string::npos);
  EXPECT_NE(basis(CurveType::Bezier, 3, {0, 1, 1}).check(0, 1).find("do not increase"),
            std::string::npos);
}

// A rational quadratic B-spline cylinder of radius 1 and height 2 (the circle's nine
// weighted points): every tessellated vertex lies on it, and its front faces outwards.
std::string cylinder(const std::string& prefix = "") {
  const double w = std::sqrt(0.5);
  const double c[9][3] = {{1, 0, 1},   {1, 1, w},  {0, 1, 1},  {-1, 1, w}, {-1, 0, 1},
                          {-1, -1, w}, {0, -1, 1}, {1, -1, w}, {1, 0, 1}};
  std::ostringstream s;
  s << prefix;
  for (double z : {0.0, 2.0})
    for (const auto& p : c) s << "v " << p[0] << ' ' << p[1] << ' ' << z << ' ' << p[2] << '\n';
  s << "cstype rat bspline\ndeg 2 1\ns 1\nsurf 0 4 0 1";
  for (int k = 1; k <= 18; ++k) s << ' ' << k;
  s << "\nparm u 0 0 0 1 1 2 2 3 3 4 4 4\nparm v 0 0 1 1\nend\n";
  return s.str();
}

TEST(FreeFormSurface, ARationalBsplineCylinderIsExactAndFacesOutwards) {
  testing::TempDir dir("ff-cylinder");
  Diagnostics d;
  const Model m = loadModel(dir.write("c.obj", cylinder()), {}, d);
  EXPECT_EQ(m.freeForm.surfaces, 1u);
  EXPECT_EQ(m.freeForm.dropped, 0u);
  ASSERT_GT(m.mesh.triangleCount(), 64u);
  EXPECT_EQ(m.mesh.triangleCount(), m.freeForm.triangles);
  for (uint32_t i : m.mesh.indices) {  // (the control points are positions too, off it)
    const Vec3f& p = m.mesh.positions[i];
    EXPECT_NEAR(std::hypot(p.x, p.y), 1.0, 2e-6);
    EXPECT_GE(p.z, -1e-6f);
    EXPECT_LE(p.z, 2.0f + 1e-6f);
  }
  // du x dv points outwards (§1.11.1's front), and so do the smooth normals.
  for (size_t t = 0; t < m.mesh.triangleCount(); ++t) {
    const Vec3f a = m.mesh.positions[m.mesh.indices[3 * t]],
                b = m.mesh.positions[m.mesh.indices[3 * t + 1]],
                c = m.mesh.positions[m.mesh.indices[3 * t + 2]];
    const Vec3f n = cross(b - a, c - a), mid = (a + b + c) * (1.0f / 3);
    EXPECT_GT(dot(n, Vec3f(mid.x, mid.y, 0)), 0.0f) << t;
    const int32_t ni = m.mesh.normalIndices[3 * t];
    ASSERT_GE(ni, 0);
    const Vec3f sn = m.mesh.normals[size_t(ni)];
    EXPECT_NEAR(sn.z, 0.0f, 1e-5);
    EXPECT_GT(dot(sn, a), 0.99f);
  }
  // The default technique keeps neighbouring normals within 5 degrees: at least 72 around.
  EXPECT_GE(m.mesh.triangleCount(), 2u * 72u);
}

TEST(FreeFormSurface, ABezierPatchInterpolatesItsCornersAndTakesItsMaterialAndTexcoords) {
  testing::TempDir dir("ff-bezier");
  dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
  std::ostringstream s;
  s << "mtllib m.mtl\n";
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      s << "v " << i << ' ' << j << ' ' << ((i == 1 || i == 2) && (j == 1 || j == 2) ? 1 : 0)
        << '\n';
  s << "usemtl red\ncstype bezier\ndeg 3 3\nstech cparma 2 2\nsurf 0 1 0 1";
  // Negative indices count back from the surf: -16 is the first vertex.
  for (int k = 16; k >= 1; --k) s << " -" << k;
  s << "\nparm u 0 1\nparm v 0 1\nend\n";
  Diagnostics d;
  const Model m = loadModel(dir.write("p.obj", s.str()), {}, d);
  ASSERT_EQ(m.freeForm.surfaces, 1u);
  // cparma 2 2 on a bicubic patch: 6 pieces each way, two triangles per cell.
  EXPECT_EQ(m.mesh.triangleCount(), 2u * 6u * 6u);
  for (uint32_t id : m.mesh.materialIds) EXPECT_EQ(m.materials[id].name, "red");
  auto has = [&](Vec3f q) { return hasVertex(m.mesh, q); };
  EXPECT_TRUE(has({0, 0, 0}));
  EXPECT_TRUE(has({3, 0, 0}));
  EXPECT_TRUE(has({0, 3, 0}));
  EXPECT_TRUE(has({3, 3, 0}));
  // The middle: S(1/2, 1/2) = (1.5, 1.5, 9/16) for this net (inner weight (3/8 + 3/8)^2).
  EXPECT_TRUE(has({1.5f, 1.5f, 0.5625f}));
  // Without vt the texture coordinates are the surface's own (u, v) (§1.11.6).
  float maxU = 0;
  for (const Vec3f& t : m.mesh.texcoords) maxU = std::max(maxU, t.x);
  EXPECT_FLOAT_EQ(maxU, 1.0f);
  // s off (the default): facet normals.
  for (int32_t n : m.mesh.normalIndices) EXPECT_LT(n, 0);
}

double area(const TriangleMesh& mesh) {
  double sum = 0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3f a = mesh.positions[mesh.indices[3 * t]],
                b = mesh.positions[mesh.indices[3 * t + 1]],
                c = mesh.positions[mesh.indices[3 * t + 2]];
    sum += 0.5 * double(length(cross(b - a, c - a)));
  }
  return sum;
}

TEST(FreeFormSurface, TrimAndHoleLoopsCutTheSurfaceByArea) {
  // §1.7 example 7's shape: a flat degree-1 surface on [0, 2]^2, kept inside a square loop
  // 0.2..1.8 except for a hole 0.8..1.2. Area: 1.6^2 - 0.4^2 = 2.4.
  const std::string obj =
      "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 2 2 0\n"
      "vp 0.2 0.2\nvp 1.8 0.2\nvp 1.8 1.8\nvp 0.2 1.8\nvp 0.2 0.2\n"
      "vp 0.8 0.8\nvp 0.8 1.2\nvp 1.2 1.2\nvp 1.2 0.8\nvp 0.8 0.8\n"
      "cstype bezier\ndeg 1\n"
      "curv2 1 2 3 4 5\nparm u 0 1 2 3 4\nend\n"
      "curv2 -5 -4 -3 -2 -1\nparm u 0 1 2 3 4\nend\n"
      "deg 1 1\nsurf 0 2 0 2 1 2 3 4\nparm u 0 2\nparm v 0 2\n"
      "trim 0 4 1\nhole 4 0 -1\nend\n";
  testing::TempDir dir("ff-trim");
  Diagnostics d;
  const Model m = loadModel(dir.write("t.obj", obj), {}, d);
  ASSERT_EQ(m.freeForm.surfaces, 1u) << d.all().size();
  EXPECT_NEAR(area(m.mesh), 2.4, 1e-5);
  // Nothing in the hole or outside the loop.
  for (size_t t = 0; t < m.mesh.triangleCount(); ++t) {
    Vec3f mid(0.0f);
    for (int k = 0; k < 3; ++k) mid = mid + m.mesh.positions[m.mesh.indices[3 * t + k]];
    mid = mid * (1.0f / 3);
    EXPECT_TRUE(mid.x > 0.2f && mid.x < 1.8f && mid.y > 0.2f && mid.y < 1.8f);
    EXPECT_FALSE(mid.x > 0.8f && mid.x < 1.2f && mid.y > 0.8f && mid.y < 1.2f);
  }
}

TEST(FreeFormSurface, ACurvedTrimLoopKeepsTheDiscArea) {
  // A unit square trimmed by a rational quadratic circle of radius 0.4 about (0.5, 0.5):
  // area pi 0.4^2 within the boundary cells' resolution.
  const double w = std::sqrt(0.5);
  const double c[9][3] = {{0.9, 0.5, 1}, {0.9, 0.9, w}, {0.5, 0.9, 1}, {0.1, 0.9, w}, {0.1, 0.5, 1},
                          {0.1, 0.1, w}, {0.5, 0.1, 1}, {0.9, 0.1, w}, {0.9, 0.5, 1}};
  std::ostringstream s;
  s << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  for (const auto& p : c) s << "vp " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  s << "cstype rat bspline\ndeg 2\ncurv2 1 2 3 4 5 6 7 8 9\nparm u 0 0 0 1 1 2 2 3 3 4 4 4\nend\n"
       "cstype bezier\ndeg 1 1\nsurf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\ntrim 0 4 1\nend\n";
  testing::TempDir dir("ff-disc");
  Diagnostics d;
  const Model m = loadModel(dir.write("d.obj", s.str()), {}, d);
  ASSERT_EQ(m.freeForm.surfaces, 1u);
  EXPECT_NEAR(area(m.mesh), 3.14159265 * 0.16, 0.003);
}

// A surface of very many segments is measured at every few of them and, when one piece a
// segment is already over its grid's share, sampled on one grid line in k (600,000 segments
// took minutes and then exceeded every cap); it still spans its whole range.
TEST(FreeFormSurface, VeryManySegmentsStayWithinTheGrid) {
  const int n = 3001;
  std::ostringstream s;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < n; ++i) s << "v " << i * 1e-3 << ' ' << j << ' ' << (i % 2) * 1e-4 << '\n';
  s << "cstype bspline\ndeg 1 1\nsurf 0 " << n - 1 << " 0 1";
  for (int k = 1; k <= 2 * n; ++k) s << ' ' << k;
  s << "\nparm u 0";
  for (int i = 0; i < n; ++i) s << ' ' << i;
  s << ' ' << n - 1 << "\nparm v 0 0 1 1\nend\n";
  testing::TempDir dir("ff-wide");
  setFreeFormTriangleBudgetForTesting(10000);  // a share of 5,000 grid points
  Diagnostics d;
  const Model m = loadModel(dir.write("w.obj", s.str()), {}, d);
  setFreeFormTriangleBudgetForTesting(freeform::kMaxFreeFormTriangles);
  ASSERT_EQ(m.freeForm.surfaces, 1u) << test::allWarnings(d);
  EXPECT_LE(m.mesh.triangleCount(), 10000u);
  EXPECT_GT(m.mesh.triangleCount(), 2000u);
  EXPECT_TRUE(hasWarning(d, 2 * n + 3,
                         "its segments alone make more than 5000 grid points: one u "
                         "grid line in"))
      << test::allWarnings(d);
  float lo = 1e30f, hi = -1e30f;
  for (const Vec3f& p : m.mesh.positions) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
  EXPECT_FLOAT_EQ(lo, 0.0f);
  EXPECT_FLOAT_EQ(hi, float((n - 1) * 1e-3));
}

// Special points (§1.7 sp) are vertices of the tessellation; at most 256 a surface are (each
// adds a grid line each way: 20,000 of them made 23 GB), with a note.
TEST(FreeFormSurface, SpecialPointsAreVerticesUpToACap) {
  auto load = [](int count, Diagnostics& d) {
    std::ostringstream s;
    s << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvp 0.3 0.7\nvp 0.55 0.2\n";
    for (int k = 2; k < count; ++k) s << "vp " << (k + 0.5) / count << " 0.5\n";
    s << "cstype bezier\ndeg 1 1\nstech cparma 1 1\nsurf 0 1 0 1 1 2 3 4\nparm u 0 1\n"
         "parm v 0 1\nsp";
    for (int k = 1; k <= count; ++k) s << ' ' << k;
    s << "\nend\n";
    testing::TempDir dir("ff-sp");
    return loadModel(dir.write("sp.obj", s.str()), {}, d);
  };
  Diagnostics d;
  const Model m = load(2, d);
  ASSERT_EQ(m.freeForm.surfaces, 1u) << test::allWarnings(d);
  EXPECT_TRUE(hasVertex(m.mesh, {0.3f, 0.7f, 0}));
  EXPECT_TRUE(hasVertex(m.mesh, {0.55f, 0.2f, 0}));
  EXPECT_EQ(m.mesh.triangleCount(), 2u * 3u * 3u);  // one cell, cut by two lines each way
  EXPECT_NEAR(area(m.mesh), 1.0, 1e-6);

  Diagnostics many;
  const Model capped = load(1000, many);
  ASSERT_EQ(capped.freeForm.surfaces, 1u);
  EXPECT_TRUE(hasWarning(many, 1008, "only 256 of its 1000 special points (sp) are made vertices"))
      << test::allWarnings(many);
  EXPECT_LE(capped.mesh.triangleCount(), 2u * 257u * 257u);
  EXPECT_NEAR(area(capped.mesh), 1.0, 1e-5);
}

// Trimming is bounded (README, Security): a loop of 4,000 points zigzagging over the whole
// surface is refused at its surface in no time (it took minutes a surface), and the file's
// trimming work is shared: past it, the trimmed surfaces fail while an untrimmed one renders.
TEST(FreeFormSurface, TrimmingWorkIsBounded) {
  std::ostringstream s;
  s << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  const int n = 4000;
  for (int k = 0; k < n; ++k) s << "vp " << (k + 0.5) / n << ' ' << (k % 2 ? 0.99 : 0.01) << '\n';
  s << "vp 0.2 0.2\nvp 0.8 0.2\nvp 0.8 0.8\nvp 0.2 0.8\nvp 0.2 0.2\n";
  s << "cstype bezier\ndeg 1\ncurv2";
  for (int k = 1; k <= n; ++k) s << ' ' << k;
  s << " 1\nparm u";
  for (int k = 0; k <= n; ++k) s << ' ' << k;
  s << "\nend\n";
  s << "curv2 -5 -4 -3 -2 -1\nparm u 0 1 2 3 4\nend\n";  // a square, for the budget's part
  const std::string surf = "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\n";
  s << "cstype bezier\ndeg 1 1\n" << surf << "trim 0 " << n << " 1\nend\n";  // zigzag
  s << surf << "trim 0 4 2\nend\n" << surf << "end\n";  // a square trim; untrimmed
  testing::TempDir dir("ff-trimwork");
  {
    Diagnostics d;
    const Model m = loadModel(dir.write("z.obj", s.str()), {}, d);
    EXPECT_EQ(m.freeForm.dropped, 1u) << test::allWarnings(d);
    EXPECT_EQ(m.freeForm.surfaces, 2u);
    bool refused = false;
    for (const auto& w : d.all())
      refused |= w.message.find("trimming loops cross its rows too often") != std::string::npos;
    EXPECT_TRUE(refused) << test::allWarnings(d);
  }
  {
    setFreeFormTrimWorkForTesting(1);
    Diagnostics d;
    const Model m = loadModel(dir.write("z.obj", s.str()), {}, d);
    setFreeFormTrimWorkForTesting(freeform::kMaxTrimWork);
    EXPECT_EQ(m.freeForm.dropped, 2u) << test::allWarnings(d);  // both trimmed ones
    EXPECT_EQ(m.freeForm.surfaces, 1u);
    EXPECT_NEAR(area(m.mesh), 1.0, 1e-5);  // the untrimmed unit square
  }
}

// Two bicubic Bezier patches that share the edge x = 3 (its four control points), the second
// far more curved: without a stech each would choose its own pieces; sharing an edge, both
// take the finer, so every vertex of that edge is a vertex of both (no crack).
std::string twoPatches(double gap, const std::string& mg) {
  std::ostringstream s;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) s << "v " << i << ' ' << j << " 0\n";  // 1-16: flat
  for (int j = 0; j < 4; ++j)
    for (int i = 1; i < 4; ++i)  // 17-28: the curved one's other three columns
      s << "v " << 3 + i + (i == 1 ? 0 : gap) << ' ' << j << ' ' << (i == 2 ? 3 : 0) << '\n';
  for (int j = 0; j < 4; ++j) s << "v " << 3 + gap << ' ' << j << " 0\n";  // 29-32: its edge
  s << mg << "cstype bezier\ndeg 3 3\nsurf 0 1 0 1";
  for (int k = 1; k <= 16; ++k) s << ' ' << k;
  s << "\nparm u 0 1\nparm v 0 1\nend\nsurf 0 1 0 1";
  for (int j = 0; j < 4; ++j) {
    if (gap == 0)
      s << ' ' << 4 * j + 4;  // the first patch's own edge points
    else
      s << ' ' << 29 + j;
    for (int i = 0; i < 3; ++i) s << ' ' << 17 + 3 * j + i;
  }
  s << "\nparm u 0 1\nparm v 0 1\nend\n";
  return s.str();
}

// Whether every vertex at x = 3 of triangles of material-free faces from surface `first`
// (triangles [0, split)) is a vertex of the other surface's triangles.
bool edgeShared(const TriangleMesh& mesh, size_t split) {
  std::vector<Vec3f> a, b;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3f p = mesh.positions[mesh.indices[3 * t + size_t(k)]];
      if (std::abs(p.x - 3.0f) < 1e-3f) (t < split ? a : b).push_back(p);
    }
  if (a.empty() || b.empty()) return false;
  for (const Vec3f& p : a)
    if (std::find(b.begin(), b.end(), p) == b.end()) return false;
  for (const Vec3f& p : b)
    if (std::find(a.begin(), a.end(), p) == a.end()) return false;
  return true;
}

TEST(FreeFormSurface, PatchesThatShareAnEdgeAreCutAlikeAndMergingGroupsWeld) {
  testing::TempDir dir("ff-patches");
  {
    Diagnostics d;
    const Model m = loadModel(dir.write("shared.obj", twoPatches(0, "")), {}, d);
    ASSERT_EQ(m.freeForm.surfaces, 2u);
    const size_t first = m.freeForm.triangles / 2;  // both cut alike: the same count each
    EXPECT_EQ(m.mesh.triangleCount(), 2 * first);
    EXPECT_GT(first, 2u * 8u * 8u);  // the curved one's needs, not the flat one's 2 triangles
    EXPECT_TRUE(edgeShared(m.mesh, first));
  }
  {
    // Edges 1e-4 apart, not sharing points: only the merging group joins them.
    Diagnostics d;
    const Model apart = loadModel(dir.write("apart.obj", twoPatches(1e-4, "")), {}, d);
    EXPECT_FALSE(edgeShared(apart.mesh, 2));
    const Model welded =
        loadModel(dir.write("mg.obj", twoPatches(1e-4, "mg 1 0.01\nstech cparma 4 4\n")), {}, d);
    ASSERT_EQ(welded.freeForm.surfaces, 2u);
    EXPECT_TRUE(edgeShared(welded.mesh, welded.freeForm.triangles / 2));
  }
}

TEST(FreeFormSurface, A211BezierPatchIsTheSpecs30Surface) {
  // §1.12: bzp v1 ... v16 is the bicubic Bezier surface of the points' rows in reverse order.
  std::ostringstream pts;
  for (int k = 0; k < 16; ++k)
    pts << "v " << k % 4 << ' ' << k / 4 << ' ' << ((k * 7) % 5) * 0.2 << '\n';
  const std::string old = pts.str() + "s 1\nres 6 6\nbzp 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n";
  const std::string now = pts.str() +
                          "s 1\ncstype bezier\ndeg 3 3\nstech cparma 2 2\nsurf 0 1 0 1 "
                          "13 14 15 16 9 10 11 12 5 6 7 8 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n";
  testing::TempDir dir("ff-211");
  Diagnostics d1, d2;
  const Model a = loadModel(dir.write("old.obj", old), {}, d1);
  const Model b = loadModel(dir.write("new.obj", now), {}, d2);
  EXPECT_EQ(d1.warningCount(), d2.warningCount());
  ASSERT_EQ(a.freeForm.surfaces, 1u);
  ASSERT_EQ(a.mesh.triangleCount(), 2u * 6u * 6u);  // res 6 6: six segments each way
  ASSERT_EQ(a.mesh.indices.size(), b.mesh.indices.size());
  for (size_t i = 0; i < a.mesh.indices.size(); ++i)
    EXPECT_EQ(a.mesh.positions[a.mesh.indices[i]], b.mesh.positions[b.mesh.indices[i]]);
}

TEST(FreeFormSurface, BadElementsAreDroppedWithTheirLineAndWhy) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
      "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n"  // 5: no cstype
      "cstype bezier\ndeg 3 3\n"
      "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n"           // 11: 4 points, needs 16
      "deg 1 1\nsurf 0 1 0 1 1 2 3 9\nparm u 0 1\nparm v 0 1\nend\n"  // 16: no vertex 9
      "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nend\n"                       // 20: no parm v
      "parm u 0 1\n"                                                  // 23: outside a body
      "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\n";               // 24: no end
  testing::TempDir dir("ff-bad");
  Diagnostics d;
  const Model m = loadModel(dir.write("b.obj", obj), {}, d);
  EXPECT_TRUE(hasWarning(d, 5, "no 'cstype'"));
  EXPECT_TRUE(hasWarning(
      d, 11, "it has 4 control points, but its degrees and parm values give 4 x 4 = 16"));
  EXPECT_TRUE(hasWarning(d, 16, "control point '9' names no vertex"));
  EXPECT_TRUE(hasWarning(d, 20, "no 'parm v'"));
  EXPECT_TRUE(hasWarning(d, 23, "outside a curv, curv2 or surf body"));
  EXPECT_TRUE(hasWarning(d, 24, "without 'end'"));
  EXPECT_EQ(m.freeForm.dropped, 4u);
  EXPECT_EQ(m.freeForm.surfaces, 1u);  // the last one, ended at the end of the file
  EXPECT_EQ(m.mesh.triangleCount(), 2u);
}

TEST(FreeFormSurface, ATaylorSurfaceThatLeavesTheSupportedRangeIsRefused) {
  // Power-basis coefficients need not bound the surface: nine coefficients of 9e11, each
  // within range, sum to 8.1e12 at (1, 1).
  std::ostringstream s;
  for (int k = 0; k < 9; ++k) s << "v 9e11 0 0\n";
  s << "cstype taylor\ndeg 2 2\nsurf 0 1 0 1";
  for (int k = 1; k <= 9; ++k) s << ' ' << k;
  s << "\nparm u 0 1\nparm v 0 1\nend\n";
  testing::TempDir dir("ff-far");
  Diagnostics d;
  const Model m = loadModel(dir.write("far.obj", s.str()), {}, d);
  EXPECT_EQ(m.freeForm.dropped, 1u);
  EXPECT_TRUE(hasWarning(d, 12, "beyond the coordinates illum renders"));
}

TEST(FreeFormSurface, AnAbsurdTechniqueIsCappedWithANote) {
  testing::TempDir dir("ff-huge");
  Diagnostics d;
  const Model m = loadModel(
      dir.write("h.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 1 1\n"
                "stech cparma 1e9 1e9\nsurf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n"),
      {}, d);
  ASSERT_EQ(m.freeForm.surfaces, 1u);
  EXPECT_TRUE(hasWarning(d, 8, "more than 256 pieces per segment"));
  EXPECT_LE(m.mesh.positions.size(), size_t(1) << 20);
  EXPECT_EQ(m.mesh.triangleCount(), 2u * 256u * 256u);  // kMaxPieces each way
}

// The file's surfaces share one triangle budget (kMaxFreeFormTriangles, here 200,000): a few
// lines of fine techniques made gigabytes. Surfaces are cut as asked until it runs short, then
// coarser, then left out, each with a warning at its line.
TEST(FreeFormSurface, AFilesSurfacesShareOneTriangleBudget) {
  testing::TempDir dir("ff-budget");
  std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bezier\ndeg 1 1\n"
      "stech cparma 100 100\n";
  for (int k = 0; k < 20; ++k) text += "surf 0 1 0 1 1 2 3 4\nparm u 0 1\nparm v 0 1\nend\n";
  setFreeFormTriangleBudgetForTesting(200000);
  Diagnostics d;
  const Model m = loadModel(dir.write("b.obj", text), {}, d);
  setFreeFormTriangleBudgetForTesting(freeform::kMaxFreeFormTriangles);
  // 100 x 100 cells, 20,000 triangles a surface: nine whole ones, a coarser tenth, no more.
  EXPECT_EQ(m.freeForm.surfaces + m.freeForm.dropped, 20u);
  EXPECT_GE(m.freeForm.surfaces, 10u);
  EXPECT_LE(m.mesh.triangleCount(), 200000u);
  EXPECT_GT(m.mesh.triangleCount(), 180000u);
  EXPECT_FALSE(hasWarning(d, 8, "coarsened"));  // the first: as asked
  int coarsened = 0, left = 0;
  for (const auto& w : d.all()) {
    coarsened += w.message.find("coarsened") != std::string::npos;
    left += w.message.find("the most illum allows them in all (200000") != std::string::npos;
  }
  EXPECT_GE(coarsened, 1) << test::allWarnings(d);
  EXPECT_EQ(size_t(left), m.freeForm.dropped) << test::allWarnings(d);
  EXPECT_GE(m.freeForm.dropped, 1u);
}

TEST(FreeFormSurface, RelativeIndicesAndStatesAreTheSameForAnyChunking) {
  // Many surfaces with relative indices after vertices of their own, parsed in 1 and 4 chunks.
  std::ostringstream s;
  s << "cstype bezier\ndeg 1 1\n";
  for (int k = 0; k < 400; ++k) {
    s << "g part" << k % 7 << "\ns " << (k % 3) << '\n';
    for (int c = 0; c < 4; ++c) s << "v " << k + (c & 1) << ' ' << (c >> 1) << ' ' << k % 5 << '\n';
    s << "surf 0 1 0 1 -4 -3 -2 -1\nparm u 0 1\nparm v 0 1\nend\n";
  }
  Diagnostics d1, d4;
  ObjData a = parseObjText(s.str(), "r.obj", d1, 1);
  setObjChunkSizeForTesting(256);  // many chunks
  ObjData b = parseObjText(s.str(), "r.obj", d4, 4);
  setObjChunkSizeForTesting(size_t(1) << 20);
  ASSERT_EQ(a.unrenderedStatements.size(), b.unrenderedStatements.size());
  for (size_t i = 0; i < a.unrenderedStatements.size(); ++i) {
    const RawStatement &x = a.unrenderedStatements[i], &y = b.unrenderedStatements[i];
    EXPECT_EQ(x.loc.line, y.loc.line);
    EXPECT_EQ(x.state.groupSet, y.state.groupSet);
    EXPECT_EQ(x.state.smoothingGroup, y.state.smoothingGroup);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(x.before[k], y.before[k]) << i;
  }
  const RawStatement& last = a.unrenderedStatements[a.unrenderedStatements.size() - 4];
  ASSERT_EQ(last.keyword, "surf");
  EXPECT_EQ(last.before[0], 1600u);
  EXPECT_EQ(last.state.smoothingGroup, 399 % 3);
}

}  // namespace
}  // namespace illum
