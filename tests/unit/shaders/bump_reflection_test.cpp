// Bump/normal-map maths (shaders/mtl/bump_mapping.h) and reflection-map projections
// (shaders/mtl/reflection_map.h), obj-mtl-spec.md §2.9, §2.10, §4.4.
#include <gtest/gtest.h>

#include <random>

#include "mtl/bump_mapping.h"
#include "mtl/reflection_map.h"

namespace illum::mtl {
namespace {

void expectVec(const Vec3f& a, const Vec3f& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(BumpMapping, ZeroHeightGivesExactlyTheInputNormal) {
  Vec3f N = normalize(Vec3f(0.3f, 0.4f, 0.86f));
  Vec3f r = bumpedNormal(N, {1, 0, 0.1f}, {0, 1, 0.2f}, 0.0f * 5.0f, 0.0f * -3.0f);  // -bm 0
  EXPECT_EQ(r, N);
}

TEST(BumpMapping, LinearHeightTiltsByHandComputedAngle) {
  // Plane z = 0, P = (L·u, L·v, 0): dP/du = (L,0,0), dP/dv = (0,L,0). h = a·u: dh/du = a.
  const float L = 2.0f, a = 0.5f;
  Vec3f N(0, 0, 1);
  Vec3f r = bumpedNormal(N, {L, 0, 0}, {0, L, 0}, a, 0.0f);
  // The surface z = a·x/L rises along +x, so the normal tilts toward −x by atan(a/L).
  float angle = std::acos(dot(r, N));
  EXPECT_NEAR(angle, std::atan(a / L), 1e-5f);
  expectVec(r, normalize(Vec3f(-a / L, 0, 1)));
  // Mirrored v (dP/dv pointing −y) must tilt the same way (orientation follows N).
  expectVec(bumpedNormal(N, {L, 0, 0}, {0, -L, 0}, a, 0.0f), r);
  // Negative bm inverts the relief.
  expectVec(bumpedNormal(N, {L, 0, 0}, {0, L, 0}, -a, 0.0f), normalize(Vec3f(a / L, 0, 1)));
  // Along v as well.
  expectVec(bumpedNormal(N, {L, 0, 0}, {0, L, 0}, 0.0f, a), normalize(Vec3f(0, -a / L, 1)));
}

TEST(BumpMapping, ClampToHemisphere) {
  Vec3f ng(0, 0, 1);
  Vec3f n = clampToHemisphere(normalize(Vec3f(1, 0, -0.5f)), ng);
  EXPECT_GT(dot(n, ng), 0.0f);
  Vec3f ok = normalize(Vec3f(0.2f, 0, 1));
  EXPECT_EQ(clampToHemisphere(ok, ng), ok);
}

TEST(BumpMapping, TangentFrameFromTriangle) {
  // Triangle in the xy plane, u along x (scale 2), v along y (scale 4).
  TangentFrame f = triangleTangentFrame({0, 0, 0}, {2, 0, 0}, {0, 4, 0}, {0, 0}, {1, 0}, {0, 1});
  EXPECT_TRUE(f.fromUv);
  expectVec(f.dPdu, {2, 0, 0});
  expectVec(f.dPdv, {0, 4, 0});
  // Rotated uvs: u along y.
  TangentFrame g = triangleTangentFrame({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, {0, 1}, {1, 0});
  expectVec(g.dPdu, {0, 1, 0});
  expectVec(g.dPdv, {1, 0, 0});
  // Degenerate uvs: an orthonormal fallback frame around the geometric normal.
  TangentFrame d = triangleTangentFrame({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5f, 0.5f}, {0.5f, 0.5f},
                                        {0.5f, 0.5f});
  EXPECT_FALSE(d.fromUv);
  EXPECT_NEAR(length(d.dPdu), 1.0f, 1e-6f);
  EXPECT_NEAR(dot(d.dPdu, Vec3f(0, 0, 1)), 0.0f, 1e-6f);
  EXPECT_NEAR(dot(d.dPdv, Vec3f(0, 0, 1)), 0.0f, 1e-6f);
  EXPECT_NEAR(dot(d.dPdu, d.dPdv), 0.0f, 1e-6f);
}

TEST(NormalMapping, FlatTexelReturnsNormalExactly) {
  Vec3f N = normalize(Vec3f(0.1f, -0.2f, 0.97f));
  Vec3f n = decodeNormalTexel({0.5f, 0.5f, 1.0f});
  EXPECT_EQ(n, Vec3f(0, 0, 1));
  EXPECT_EQ(applyNormalMap(N, {1, 0, 0}, {0, 1, 0}, n), N);
  EXPECT_EQ(normalMapStrength(decodeNormalTexel({0.9f, 0.2f, 0.6f}), 0.0f), Vec3f(0, 0, 1));
}

TEST(NormalMapping, TiltedTexelRotatesInTangentFrame) {
  // Texel pointing 45° toward +u (red up): in a frame with dP/du = +X, the normal tilts to +X.
  const float c = 0.5f + 0.5f * std::sqrt(0.5f);
  Vec3f n = decodeNormalTexel({c, 0.5f, c});
  expectVec(n, normalize(Vec3f(1, 0, 1)));
  Vec3f N(0, 0, 1);
  expectVec(applyNormalMap(N, {3, 0, 0}, {0, 2, 0}, n), normalize(Vec3f(1, 0, 1)));
  // Green = +Y (OpenGL): a texel toward +v tilts toward dP/dv.
  Vec3f ng = decodeNormalTexel({0.5f, c, c});
  expectVec(applyNormalMap(N, {1, 0, 0}, {0, 1, 0}, ng), normalize(Vec3f(0, 1, 1)));
  // DirectX maps flip green.
  expectVec(applyNormalMap(N, {1, 0, 0}, {0, 1, 0}, decodeNormalTexel({0.5f, c, c}, true)),
            normalize(Vec3f(0, -1, 1)));
  // The frame follows the surface: with u along +Y the +u tilt goes to +Y.
  expectVec(applyNormalMap(N, {0, 1, 0}, {-1, 0, 0}, n), normalize(Vec3f(0, 1, 1)));
  // Mirrored uv (dP/dv = −Y): a +v tilt follows dP/dv.
  expectVec(applyNormalMap(N, {1, 0, 0}, {0, -1, 0}, ng), normalize(Vec3f(0, -1, 1)));
  // Strength 0.5 lies between.
  Vec3f half = normalMapStrength(n, 0.5f);
  EXPECT_GT(half.z, n.z);
  EXPECT_LT(half.z, 1.0f);
}

TEST(ReflectionMap, LatLongMatchesEnvironmentConvention) {
  // u = 0.5 + atan2(x, −z)/(2π), v = acos(y)/π (src/lights/environment.cpp).
  Vec2f up = latLongUv({0, 1, 0});
  EXPECT_NEAR(up.y, 0.0f, 1e-6f);
  Vec2f down = latLongUv({0, -1, 0});
  EXPECT_NEAR(down.y, 1.0f, 1e-6f);
  Vec2f front = latLongUv({0, 0, -1});
  EXPECT_NEAR(front.x, 0.5f, 1e-6f);
  EXPECT_NEAR(front.y, 0.5f, 1e-6f);
  EXPECT_NEAR(latLongUv({1, 0, 0}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(latLongUv({-1, 0, 0}).x, 0.25f, 1e-6f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Vec3f d = normalize(Vec3f(U(rng), U(rng), U(rng)));
    Vec2f uv = latLongUv(d);
    float u = 0.5f + std::atan2(d.x, -d.z) * kInv2Pi;
    u -= std::floor(u);
    EXPECT_NEAR(uv.x, u, 1e-6f);
    EXPECT_NEAR(uv.y, std::acos(d.y) * kInvPi, 1e-6f);
    expectVec(latLongDirection(uv), d, 1e-4f);
  }
}

TEST(ReflectionMap, CubeAxesHitFaceCentres) {
  struct Case {
    Vec3f d;
    CubeFace f;
  } cases[] = {{{0, 1, 0}, CubeFace::Top},    {{0, -1, 0}, CubeFace::Bottom},
               {{0, 0, -1}, CubeFace::Front}, {{0, 0, 1}, CubeFace::Back},
               {{-1, 0, 0}, CubeFace::Left},  {{1, 0, 0}, CubeFace::Right}};
  for (const Case& c : cases) {
    CubeLookup l = cubeLookup(c.d);
    EXPECT_EQ(l.face, c.f);
    EXPECT_NEAR(l.uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(l.uv.y, 0.5f, 1e-6f);
  }
  // Orientation: on the front face +X is to the right and +Y up (v down).
  Vec2f fr = cubeLookup(normalize(Vec3f(0.5f, 0.5f, -1))).uv;
  EXPECT_NEAR(fr.x, 0.75f, 1e-6f);
  EXPECT_NEAR(fr.y, 0.25f, 1e-6f);
}

TEST(ReflectionMap, CubeIsContinuousAcrossEdgesAndInvertible) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(-1, 1);
  for (int i = 0; i < 500; ++i) {
    Vec3f d = normalize(Vec3f(U(rng), U(rng), U(rng)));
    CubeLookup l = cubeLookup(d);
    expectVec(normalize(cubeDirection(l.face, l.uv)), d, 1e-5f);
  }
  // Every pair of adjacent faces: points on the shared edge get the same direction from both
  // faces, and a direction just across the edge lands next to the edge on the other face.
  const CubeFace faces[6] = {CubeFace::Top,  CubeFace::Bottom, CubeFace::Front,
                             CubeFace::Back, CubeFace::Left,   CubeFace::Right};
  int edgesChecked = 0;
  for (CubeFace a : faces)
    for (CubeFace b : faces) {
      Vec3f fa = cubeFaceAxes(a).forward, fb = cubeFaceAxes(b).forward;
      if (dot(fa, fb) != 0.0f) continue;  // same or opposite face
      ++edgesChecked;
      for (float s = -0.9f; s <= 0.9f; s += 0.3f) {
        Vec3f along = cross(fa, fb);
        Vec3f e = fa + fb + along * s;  // on the edge between a and b
        Vec2f ua = cubeFaceUv(a, e), ub = cubeFaceUv(b, e);
        expectVec(normalize(cubeDirection(a, ua)), normalize(e), 1e-5f);
        expectVec(normalize(cubeDirection(b, ub)), normalize(e), 1e-5f);
        // The edge point is on the border of both faces.
        auto onBorder = [](Vec2f uv) {
          return std::fabs(uv.x) < 1e-5f || std::fabs(uv.x - 1) < 1e-5f ||
                 std::fabs(uv.y) < 1e-5f || std::fabs(uv.y - 1) < 1e-5f;
        };
        EXPECT_TRUE(onBorder(ua));
        EXPECT_TRUE(onBorder(ub));
        // Just inside b: the lookup picks b, next to where a's edge was.
        Vec3f inB = normalize(e + fb * 1e-3f);
        CubeLookup l = cubeLookup(inB);
        EXPECT_EQ(l.face, b);
        EXPECT_NEAR(l.uv.x, ub.x, 2e-3f);
        EXPECT_NEAR(l.uv.y, ub.y, 2e-3f);
      }
    }
  EXPECT_EQ(edgesChecked, 24);  // 12 edges, both orders
  // The documented table: front's top row touches top's bottom row; left's right edge meets
  // front's left edge.
  Vec3f ft = normalize(Vec3f(0, 1, -1));
  EXPECT_NEAR(cubeFaceUv(CubeFace::Front, ft).y, 0.0f, 1e-6f);
  EXPECT_NEAR(cubeFaceUv(CubeFace::Top, ft).y, 1.0f, 1e-6f);
  Vec3f lf = normalize(Vec3f(-1, 0, -1));
  EXPECT_NEAR(cubeFaceUv(CubeFace::Left, lf).x, 1.0f, 1e-6f);
  EXPECT_NEAR(cubeFaceUv(CubeFace::Front, lf).x, 0.0f, 1e-6f);
}

TEST(ReflectionMap, SharpnessBlur) {
  EXPECT_NEAR(sharpnessToBlurAngle(60), std::sqrt(2.0f / 62.0f), 1e-6f);
  EXPECT_GT(sharpnessToBlurAngle(10), sharpnessToBlurAngle(100));
  EXPECT_GT(sharpnessToBlurAngle(100), sharpnessToBlurAngle(1000));
  EXPECT_NEAR(sharpnessToBlurAngle(-5), 1.0f, 1e-6f);
  BlurST b = latLongBlur(60);
  EXPECT_NEAR(b.t, 2 * b.s, 1e-6f);  // π tall vs 2π wide
}

}  // namespace
}  // namespace illum::mtl
