// The generated stage: a closed, outward-facing shader ball with convex, concave and flat
// parts, square texels at the equator; the studio's soft boxes where they should be.
#include "lookdev/shader_ball.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "lights/environment.h"
#include "lookdev/studio_environment.h"

namespace illum {
namespace {

Vec3f P(const TriangleMesh& m, size_t t, int k) { return m.positions[m.indices[3 * t + k]]; }
Vec3f N(const TriangleMesh& m, size_t t, int k) {
  return m.normals[size_t(m.normalIndices[3 * t + k])];
}

// Volume by the divergence theorem: positive and near the expected value only when the
// surface is closed and wound outwards.
double signedVolume(const TriangleMesh& m, uint32_t material) {
  double v = 0;
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    if (m.materialIds[t] != material) continue;
    v += double(dot(P(m, t, 0), cross(P(m, t, 1), P(m, t, 2)))) / 6.0;
  }
  return v;
}

TEST(ShaderBall, ClosedOutwardAndWithConvexConcaveAndFlatParts) {
  StageGeometry g;
  g.ground = false;
  Bounds3f bounds;
  const TriangleMesh m = buildStageMesh(g, &bounds);
  ASSERT_GT(m.triangleCount(), 1000u);
  // A sphere of 0.8 (2.14) plus the base, less the dish and groove: between 1.8 and 2.6.
  const double volume = signedVolume(m, kStageBallMaterial);
  EXPECT_GT(volume, 1.8);
  EXPECT_LT(volume, 2.6);
  EXPECT_NEAR(bounds.lo.y, 0.0f, 1e-5f);  // stands on the ground

  // Every edge (by position) is shared by exactly two triangles: closed.
  std::map<std::tuple<float, float, float, float, float, float>, int> edges;
  for (size_t t = 0; t < m.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      Vec3f a = P(m, t, k), b = P(m, t, (k + 1) % 3);
      if (std::tie(a.x, a.y, a.z) > std::tie(b.x, b.y, b.z)) std::swap(a, b);
      ++edges[{a.x, a.y, a.z, b.x, b.y, b.z}];
    }
  size_t open = 0;
  for (const auto& [e, n] : edges) open += n != 2;
  EXPECT_EQ(open, 0u);

  size_t flatUp = 0, concave = 0, convex = 0, facing = 0;
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3f ng = normalize(cross(P(m, t, 1) - P(m, t, 0), P(m, t, 2) - P(m, t, 0)));
    const Vec3f ns = N(m, t, 0);
    facing += dot(ng, ns) > 0.5f;
    const Vec3f c = (P(m, t, 0) + P(m, t, 1) + P(m, t, 2)) / 3.0f;
    if (ng.y > 0.999f && c.y > 0.05f) ++flatUp;  // base top, inset ledge, top ring
    // Concave: the shading normal leans towards the axis while the point is off it (the dish)
    // or the normals of a profile bend towards the surface (the neck): both turn the normal
    // against the radial direction as the profile goes up.
    const Vec3f radial = normalize(Vec3f(c.x, 0, c.z));
    if (dot(ns, radial) < -0.05f && ns.y > 0) ++concave;
    if (dot(ns, radial) > 0.5f && c.y > 0.6f) ++convex;
  }
  EXPECT_GT(facing, m.triangleCount() * 99 / 100) << "shading normals agree with the winding";
  EXPECT_GT(flatUp, 100u);
  EXPECT_GT(concave, 100u);
  EXPECT_GT(convex, 1000u);

  // uv: four repeats around, square texels at the equator (dP/du and dP/dv of equal length).
  float uMax = 0;
  for (const Vec3f& uv : m.texcoords) uMax = std::max(uMax, uv.x);
  EXPECT_NEAR(uMax, 4.0f, 1e-3f);
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3f c = (P(m, t, 0) + P(m, t, 1) + P(m, t, 2)) / 3.0f;
    if (std::fabs(c.y - 1.12f) > 0.05f || std::hypot(c.x, c.z) < 0.75f) continue;
    const Vec3f e1 = P(m, t, 1) - P(m, t, 0), e2 = P(m, t, 2) - P(m, t, 0);
    const Vec3f* uv[3];
    for (int k = 0; k < 3; ++k) uv[k] = &m.texcoords[size_t(m.texcoordIndices[3 * t + k])];
    const float du1 = uv[1]->x - uv[0]->x, dv1 = uv[1]->y - uv[0]->y;
    const float du2 = uv[2]->x - uv[0]->x, dv2 = uv[2]->y - uv[0]->y;
    const float det = du1 * dv2 - du2 * dv1;
    const Vec3f dPdu = (e1 * dv2 - e2 * dv1) / det, dPdv = (e2 * du1 - e1 * du2) / det;
    EXPECT_NEAR(length(dPdu) / length(dPdv), 1.0f, 0.05f);
    EXPECT_GT(dPdv.y, 0) << "v grows upwards";
    break;
  }
}

TEST(ShaderBall, OtherShapesGroundAndChecks) {
  for (BallShape s : {BallShape::Sphere, BallShape::Cube, BallShape::ShaderBall}) {
    StageGeometry g;
    g.shape = s;
    g.ground = false;
    const TriangleMesh m = buildStageMesh(g, nullptr);
    EXPECT_GT(signedVolume(m, kStageBallMaterial), 0.5) << ballShapeName(s);
  }
  StageGeometry g;
  g.check = true;
  const TriangleMesh m = buildStageMesh(g, nullptr);
  std::map<uint32_t, int> per;
  for (uint32_t id : m.materialIds) ++per[id];
  EXPECT_EQ(per[kStageGroundMaterial], 2);
  EXPECT_GT(per[kStageGreyCardMaterial], 100);
  EXPECT_GT(per[kStageChromeMaterial], 100);
  EXPECT_EQ(parseBallShape("cube"), BallShape::Cube);
  EXPECT_FALSE(parseBallShape("teapot"));
}

// The outline of an n-gon of r pixels departs from its circle by r (1 - cos(pi / n)): the chosen
// segments keep that within a quarter pixel, one fewer would not, and the count grows with the
// ball's size on the image.
TEST(ShaderBall, SegmentsFitTheBallsSizeOnTheImage) {
  const float tanHalf = std::tan(14.0f * kPi / 180.0f);
  int last = 0;
  for (int height : {512, 1024, 2048, 4096}) {
    const float distance = 5.2f;
    const int n = ballSegmentsForView(distance, tanHalf, height);
    const double r = kBallRadius / (distance * tanHalf) * 0.5 * height;
    EXPECT_LE(r * (1 - std::cos(kPi / n)), 0.25 + 1e-6) << height;
    if (n > 48 && n < 512) EXPECT_GT(r * (1 - std::cos(kPi / (n - 1))), 0.25) << height;
    EXPECT_GT(n, last) << height;
    last = n;
  }
  EXPECT_EQ(ballSegmentsForView(5.2f, tanHalf, 512), 56);
  EXPECT_EQ(ballSegmentsForView(5.2f, tanHalf, 16), 48);        // small cells: the floor
  EXPECT_EQ(ballSegmentsForView(5.2f, tanHalf, 1 << 20), 512);  // the ceiling
  EXPECT_EQ(ballSegmentsForView(0.0f, tanHalf, 512), 512);      // (degenerate views stay finite)

  StageGeometry coarse, fine;
  coarse.ground = fine.ground = false;
  coarse.detail = 56;
  fine.detail = 112;
  EXPECT_EQ(2 * buildStageMesh(coarse, nullptr).triangleCount(),
            buildStageMesh(fine, nullptr).triangleCount());
}

TEST(StudioEnvironment, SoftBoxesHorizonAndFloor) {
  // The key is at the camera's front left and up, the backdrop dark, the floor grey.
  const Vec3f key = normalize(Vec3f(-std::sin(0.7f), std::tan(0.56f), std::cos(0.7f)));
  EXPECT_GT(luminance(studioRadiance(key)), 8.0f);
  EXPECT_LT(luminance(studioRadiance(normalize(Vec3f(0, 0.6f, -1)))), 0.2f);
  const float floorL = luminance(studioRadiance(Vec3f(0, -1, 0)));
  EXPECT_GT(floorL, 0.03f);
  EXPECT_LT(floorL, 0.2f);
  EXPECT_GT(luminance(studioRadiance(normalize(Vec3f(0, 0.005f, -1)))),
            luminance(studioRadiance(normalize(Vec3f(0, 0.3f, -1)))));

  // The image agrees with the function through the environment's own mapping.
  const ImageRGBA image = makeStudioEnvironment(256);
  ASSERT_EQ(image.height, 128);
  const Environment env = Environment::fromImage(image, false, 1.0f, 0.0f);
  ASSERT_TRUE(env.active());
  EXPECT_NEAR(luminance(env.radiance(key)), luminance(studioRadiance(key)),
              0.25f * luminance(studioRadiance(key)));
  EXPECT_GT(env.averageLuminance(), 0.2f);
  EXPECT_LT(env.averageLuminance(), 2.0f);
}

// Each texel is the mean of studioRadiance at its four sample directions, bit for bit (the
// generator works the directions' trigonometry and the backdrop out once per row and column).
TEST(StudioEnvironment, TexelsAreTheFunctionsMeanAtFourSamples) {
  const int width = 96, height = 48;
  const ImageRGBA image = makeStudioEnvironment(width);
  ASSERT_EQ(image.height, height);
  int bright = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      Vec3f sum(0.0f);
      for (int sy = 0; sy < 2; ++sy)
        for (int sx = 0; sx < 2; ++sx) {
          const float u = (float(x) + 0.25f + 0.5f * float(sx)) / float(width);
          const float v = (float(y) + 0.25f + 0.5f * float(sy)) / float(height);
          const float phi = (u - 0.5f) * 2 * kPi, theta = v * kPi;
          sum += studioRadiance(Vec3f(std::sin(theta) * std::sin(phi), std::cos(theta),
                                      -std::sin(theta) * std::cos(phi)));
        }
      const float* p = image.at(x, y);
      ASSERT_EQ(p[0], 0.25f * sum.x) << x << ", " << y;
      ASSERT_EQ(p[1], 0.25f * sum.y) << x << ", " << y;
      ASSERT_EQ(p[2], 0.25f * sum.z) << x << ", " << y;
      ASSERT_EQ(p[3], 1.0f);
      bright += p[1] > 1.0f;  // the boxes are in it
    }
  EXPECT_GT(bright, 20);
}

}  // namespace
}  // namespace illum
