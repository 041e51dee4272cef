// The lookdev stage's camera frames what must be seen in a cell of any aspect ratio: the ball
// (its top in a close-up) and, with --check, the grey card and chrome spheres, each with a
// margin; the square views keep their fields of view.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lookdev/lookdev_stage.h"

namespace illum {
namespace {

// Where `p` lands on the image plane: x and y in [-1, 1] inside the frame.
Vec2f project(const Camera& c, Vec3f p) {
  const Vec3f d = p - c.origin;
  const float z = dot(d, c.forward);
  return Vec2f(dot(d, c.right) / (z * c.tanHalfFovY * c.aspect),
               dot(d, c.up) / (z * c.tanHalfFovY));
}

// The largest |x| or |y| of the stage's vertices of `material` (above `minY`).
float reach(const LookdevStage& stage, uint32_t material, float minY = -1e9f) {
  const TriangleMesh& m = stage.model().mesh;
  float r = 0;
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    if (m.materialIds[t] != material) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec3f p = m.positions[m.indices[3 * t + k]];
      if (p.y < minY) continue;
      const Vec2f s = project(stage.scene().camera, p);
      r = std::max({r, std::fabs(s.x), std::fabs(s.y)});
    }
  }
  return r;
}

// A sphere's farthest image point off the axis, from points all over it.
float sphereReach(const Camera& c, Vec3f centre, float radius) {
  float r = 0;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j <= 32; ++j) {
      const float phi = 2 * kPi * float(i) / 64, theta = kPi * float(j) / 32;
      const Vec3f p = centre + Vec3f(std::sin(theta) * std::cos(phi), std::cos(theta),
                                     std::sin(theta) * std::sin(phi)) *
                                   radius;
      const Vec2f s = project(c, p);
      r = std::max({r, std::fabs(s.x), std::fabs(s.y)});
    }
  return r;
}

StageOptions options(int width, int height, bool check, bool closeup) {
  StageOptions o;
  o.width = width;
  o.height = height;
  o.geometry.check = check;
  o.closeup = closeup;
  return o;
}

TEST(StageCamera, ReferenceBallsAndTheBallStayInFrameAtEveryAspect) {
  const int sizes[][2] = {{128, 128}, {96, 128}, {72, 128}, {128, 72}, {256, 64}, {40, 160}};
  for (const bool closeup : {false, true})
    for (const bool check : {false, true})
      for (const auto& size : sizes) {
        SCOPED_TRACE(fmt::format("{}x{}{}{}", size[0], size[1], check ? " --check" : "",
                                 closeup ? " --closeup" : ""));
        const StageOptions o = options(size[0], size[1], check, closeup);
        const LookdevStage stage(o);
        const Camera& c = stage.scene().camera;
        EXPECT_EQ(c.width, size[0]);
        EXPECT_EQ(c.height, size[1]);
        // The whole ball, or the close-up's top (the inset band, y 1.3 and up, and the dish).
        EXPECT_LT(reach(stage, kStageBallMaterial, closeup ? 1.3f : -1e9f), 0.98f);
        if (!check) continue;
        EXPECT_LT(reach(stage, kStageGreyCardMaterial), 0.95f);
        EXPECT_LT(reach(stage, kStageChromeMaterial), 0.95f);
        for (const float side : {-1.0f, 1.0f})
          EXPECT_LT(sphereReach(c, Vec3f(side * kCheckBallX, kCheckBallRadius, kCheckBallZ),
                                kCheckBallRadius),
                    0.95f);
      }
}

TEST(StageCamera, SquareAndWideViewsKeepTheirFieldOfView) {
  for (const auto& size : {std::pair{512, 512}, std::pair{96, 96}, std::pair{200, 100}}) {
    EXPECT_EQ(stageCameraDesc(options(size.first, size.second, false, false)).fov, 28.0f);
    EXPECT_EQ(stageCameraDesc(options(size.first, size.second, false, true)).fov, 22.0f);
  }
  // What the stage renders through is this description's camera.
  const StageOptions o = options(72, 128, true, false);
  const LookdevStage stage(o);
  const CameraDesc d = stageCameraDesc(o);
  EXPECT_EQ(stage.cameraDesc().fov, d.fov);
  EXPECT_GT(d.fov, 34.0f);
  EXPECT_NEAR(stage.scene().camera.tanHalfFovY, std::tan(0.5f * d.fov * kPi / 180.0f), 1e-6f);
  EXPECT_EQ(stage.scene().camera.origin, *d.from);
}

// The stage without its ground keeps the ground's illum 10 material, which no triangle then
// uses: it hides nothing and costs nothing (no hidden triangles, no ray masks, plain occlusion
// for the shadows). With the ground, its triangles are the hidden ones.
TEST(StageCamera, AGroundlessStageHidesNothing) {
  for (const bool ground : {false, true}) {
    SCOPED_TRACE(ground ? "ground" : "no ground");
    StageOptions o = options(64, 64, false, false);
    o.geometry.ground = ground;
    const LookdevStage stage(o);
    const RenderScene& scene = stage.scene();
    ASSERT_GT(scene.materials.size(), size_t(kStageGroundMaterial));
    EXPECT_TRUE(scene.materials[kStageGroundMaterial].matte);
    EXPECT_EQ(scene.hiddenTriangles.empty(), !ground);
    EXPECT_EQ(scene.mattesHidden, ground);
    EXPECT_FALSE(scene.shadowsNeedTransmittance);
  }
}

}  // namespace
}  // namespace illum
