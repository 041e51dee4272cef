// Scene setup (app/scene_setup.h): the plan a render and `illum info` share, namely the studio
// decision, the environment, the light census and the camera's reason.
#include "app/scene_setup.h"

#include <gtest/gtest.h>

#include "test_scene.h"

namespace illum {
namespace {

using testing::TempDir;

PreparedScene planned(const std::filesystem::path& scene, Diagnostics& diagnostics) {
  PreparedScene s;
  s.description = loadSceneDescription(scene, {});
  loadPreparedScene(s, {}, diagnostics);
  planRender(s, diagnostics, false);
  return s;
}

bool warned(const Diagnostics& d, const std::string& category) {
  for (const Diagnostic& x : d.all())
    if (x.category == category) return true;
  return false;
}

const char* kTetrahedron =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST(ScenePlan, ABareObjWithoutEmittersGetsTheStudio) {
  TempDir dir;
  auto obj = dir.write("t.obj", kTetrahedron);
  Diagnostics d;
  const PreparedScene s = planned(obj, d);
  EXPECT_TRUE(s.plan.studio);
  EXPECT_TRUE(s.plan.census.studioKey);
  EXPECT_EQ(s.plan.census.count(), 1u);
  EXPECT_EQ(s.plan.lights.size(), 1u);
  EXPECT_EQ(s.plan.environment.kind, EnvironmentPlan::Kind::Uniform);
  EXPECT_FLOAT_EQ(s.plan.environment.radiance.y, 0.3f);
  EXPECT_EQ(s.plan.cameraWhy.rfind("auto camera: up +y", 0), 0u) << s.plan.cameraWhy;
  EXPECT_TRUE(warned(d, "default-light"));
  EXPECT_EQ(s.plan.census.text().rfind("1 light (the studio's key light); environment: studio", 0),
            0u)
      << s.plan.census.text();
}

TEST(ScenePlan, EmittersAndSceneLightsAreCountedAndNoDefaultLightIsAdded) {
  TempDir dir;
  dir.write("m.mtl", "newmtl lamp\nKe 1 1 1\nnewmtl grey\nKd 0.5 0.5 0.5\n");
  dir.write("t.obj",
            std::string("mtllib m.mtl\nusemtl lamp\n") + kTetrahedron + "usemtl grey\nf 2 3 4\n");
  auto scene = dir.write("s.toml",
                         "obj = \"t.obj\"\n[camera]\nfrom = [3.0, 2.0, 4.0]\n"
                         "[[light]]\ntype = \"point\"\nposition = [0.0, 3.0, 0.0]\n"
                         "[[light]]\ntype = \"directional\"\n");
  Diagnostics d;
  const PreparedScene s = planned(scene, d);
  EXPECT_FALSE(s.plan.studio);
  EXPECT_EQ(s.plan.census.emissiveTriangles, 4u);
  EXPECT_EQ(s.plan.census.sceneLights, (std::vector<std::string>{"point", "directional"}));
  EXPECT_EQ(s.plan.census.count(), 6u);
  EXPECT_EQ(s.plan.environment.kind, EnvironmentPlan::Kind::None);
  EXPECT_EQ(s.plan.census.text(),
            "6 lights (4 emissive triangles, 1 directional light and 1 point light); "
            "environment: none (black)");
  EXPECT_EQ(s.plan.cameraWhy, "from the scene file");
  EXPECT_FLOAT_EQ(s.plan.camera.origin.x, 3.0f);
  EXPECT_FALSE(warned(d, "default-light"));
}

TEST(ScenePlan, ASceneFileWithoutEmittersIsLitByTheDefaultWhiteEnvironment) {
  TempDir dir;
  dir.write("t.obj", kTetrahedron);
  auto scene = dir.write("s.toml", "obj = \"t.obj\"\n");
  Diagnostics d;
  const PreparedScene s = planned(scene, d);
  EXPECT_FALSE(s.plan.studio) << "scene files keep their explicit semantics";
  EXPECT_TRUE(s.plan.environment.isDefault);
  EXPECT_FLOAT_EQ(s.plan.environment.radiance.x, 1.0f);
  EXPECT_EQ(s.plan.census.count(), 0u);
  EXPECT_TRUE(warned(d, "default-light"));
}

}  // namespace
}  // namespace illum
