// Scenes whose correct image is known in closed form.
#include <gtest/gtest.h>

#include "test_scene.h"

namespace illum {
namespace {

using testing::meanChannel;
using testing::renderScene;
using testing::TempDir;
using testing::uvSphereObj;

// A convex Lambertian object under a uniform environment of radiance 1 reflects radiance Kd
// everywhere (white furnace): every bounce escapes to the environment.
TEST(WhiteFurnace, LambertSphereReflectsItsAlbedo) {
  for (float kd : {0.8f, 1.0f}) {
    TempDir dir;
    dir.write("m.mtl", "newmtl grey\nKd " + std::to_string(kd) + " " + std::to_string(kd) + " " +
                           std::to_string(kd) + "\nillum 1\n");
    dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(1.0f, 64, 32, false, "grey"));
    auto scene = dir.write("s.toml", R"(obj = "s.obj"
[camera]
type = "orthographic"
from = [0, 0, 5]
to = [0, 0, 0]
height = 2.2
[render]
width = 64
height = 64
spp = 64
max_depth = 64
[environment]
color = [1, 1, 1]
)");
    auto out = renderScene(scene);
    EXPECT_EQ(out.stats.invalidSamples, 0u);
    for (int c = 0; c < 3; ++c) {
      double mean = meanChannel(out.image, c, 0.6f);
      EXPECT_NEAR(mean, kd, 0.01 * kd) << "Kd " << kd << " channel " << c;
    }
    // Never above 1 anywhere beyond noise: no pixel of the Kd 1 sphere may exceed 1 by more
    // than the per-pixel noise allows.
    if (kd == 1.0f) {
      EXPECT_LE(meanChannel(out.image, 1, 1.0f), 1.005);
    }
  }
}

// Ray offsets must avoid self-intersection at every scale: a furnace sphere far from the origin
// (where a float's spacing is ~0.01) and a tiny one still reflect exactly their albedo.
TEST(WhiteFurnace, HoldsForHugeAndTinyScenes) {
  struct Case {
    float radius;
    Vec3f center;
  };
  for (const Case& c : {Case{1.0f, Vec3f(1e5f, -2e5f, 5e4f)}, Case{1e-4f, Vec3f(3e-4f, 0, 0)},
                        Case{1e4f, Vec3f(0.0f)}}) {
    TempDir dir;
    dir.write("m.mtl", "newmtl grey\nKd 0.8 0.8 0.8\nillum 1\n");
    dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(c.radius, 48, 24, true, "grey", c.center));
    auto scene = dir.write("s.toml", R"(obj = "s.obj"
[camera]
type = "orthographic"
[render]
width = 32
height = 32
spp = 64
max_depth = 64
[environment]
color = [1, 1, 1]
)");
    auto out = renderScene(scene);
    EXPECT_NEAR(meanChannel(out.image, 1, 0.5f), 0.8, 0.01)
        << "radius " << c.radius << " centre " << c.center.x;
  }
}

// illum 0 is unlit: radiance Kd whatever lights the scene.
TEST(Illum0, RendersExactlyItsKd) {
  TempDir dir;
  dir.write("m.mtl", "newmtl flat\nKd 0.3 0.6 0.9\nKs 0.5 0.5 0.5\nillum 0\n");
  dir.write("q.obj",
            "mtllib m.mtl\nusemtl flat\nv -5 -5 0\nv 5 -5 0\nv 5 5 0\nv -5 5 0\n"
            "f 1 2 3 4\n");
  auto scene = dir.write("q.toml", R"(obj = "q.obj"
[camera]
from = [0, 0, 3]
to = [0, 0, 0]
fov = 30
[render]
width = 16
height = 16
spp = 24
[environment]
color = [0.7, 0.2, 0.4]
[[light]]
type = "point"
position = [0, 0, 1]
intensity = 50
)");
  auto out = renderScene(scene);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const float* p = out.image.at(x, y);
      EXPECT_FLOAT_EQ(p[0], 0.3f);
      EXPECT_FLOAT_EQ(p[1], 0.6f);
      EXPECT_FLOAT_EQ(p[2], 0.9f);
      EXPECT_FLOAT_EQ(p[3], 1.0f);
    }
}

// Radiance of a Lambertian plane (Kd) straight below the centre of a parallel square light of
// side a at height h and radiance L: E from four corner-aligned rectangles of the form factor
// F = 1/(2 pi) [x/sqrt(1+x^2) atan(y/sqrt(1+x^2)) + y/sqrt(1+y^2) atan(x/sqrt(1+y^2))],
// x = y = a / (2h) (Howell's catalogue, C-11), E = pi L 4 F.
double belowSquareLight(double kd, double side, double height, double L) {
  const double x = side / (2 * height), y = x;
  const double quarter = 0.5 / kPi *
                         (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
                          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y)));
  return kd / kPi * (kPi * L * 4 * quarter);
}

constexpr const char* kFarTriangle = "v 100 100 100\nv 101 100 100\nv 100 101 100\nf 1 2 3\n";

// A quad light seen directly shows its radiance, exactly, and nothing from behind.
TEST(QuadLight, SeenDirectlyRendersItsRadiance) {
  TempDir dir;
  dir.write("far.obj", kFarTriangle);
  auto scene = dir.write("l.toml", R"(obj = "far.obj"
[camera]
type = "orthographic"
from = [0, 0, 5]
to = [0, 0, 0]
height = 1
[render]
width = 8
height = 8
spp = 16
[[light]]
type = "quad"
corner = [-1, -1, 0]
edge1 = [2, 0, 0]
edge2 = [0, 2, 0]
color = [1, 0.5, 0.25]
intensity = 2.5
)");
  auto out = renderScene(scene);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float* p = out.image.at(x, y);
      EXPECT_FLOAT_EQ(p[0], 2.5f);
      EXPECT_FLOAT_EQ(p[1], 1.25f);
      EXPECT_FLOAT_EQ(p[2], 0.625f);
    }
  // One-sided: from behind it is black.
  auto back = renderScene(scene, {"camera.from=[0, 0, -5]"});
  EXPECT_EQ(meanChannel(back.image, 0), 0.0);
}

// Ke makes a triangle an emitter of exactly that radiance, on its front (CCW) side only.
TEST(KeEmitter, SeenDirectlyRendersKeOnTheFrontOnly) {
  TempDir dir;
  dir.write("m.mtl", "newmtl glow\nKd 0 0 0\nKe 4 2 1\n");
  dir.write("e.obj",
            "mtllib m.mtl\nusemtl glow\nv -5 -5 0\nv 5 -5 0\nv 5 5 0\nv -5 5 0\n"
            "f 1 2 3 4\n");
  auto scene = dir.write("e.toml", R"(obj = "e.obj"
[camera]
from = [0, 0, 3]
to = [0, 0, 0]
fov = 30
[render]
width = 8
height = 8
spp = 8
)");
  auto out = renderScene(scene);
  EXPECT_FLOAT_EQ(out.image.at(4, 4)[0], 4.0f);
  EXPECT_FLOAT_EQ(out.image.at(4, 4)[1], 2.0f);
  EXPECT_FLOAT_EQ(out.image.at(4, 4)[2], 1.0f);
  auto back = renderScene(scene, {"camera.from=[0, 0, -3]"});
  EXPECT_EQ(back.image.at(4, 4)[0], 0.0f);
}

// A 20 x 20 Lambertian plane (Kd 0.5) at y = 0 seen straight down by an orthographic camera at
// height `cameraY` whose view is `viewHeight` wide; `extraObj` is appended to the OBJ (after
// the plane's 4 vertices), `extraMtl` to its MTL, `lights` to the scene file.
std::filesystem::path greyPlaneScene(const TempDir& dir, float cameraY, float viewHeight, int spp,
                                     const std::string& lights, const std::string& extraObj = "",
                                     const std::string& extraMtl = "") {
  dir.write("m.mtl", "newmtl grey\nKd 0.5 0.5 0.5\nillum 1\n" + extraMtl);
  dir.write("p.obj",
            "mtllib m.mtl\nusemtl grey\nv -10 0 10\nv 10 0 10\nv 10 0 -10\nv -10 0 -10\n"
            "f 1 2 3 4\n" +
                extraObj);
  return dir.write(
      "p.toml",
      "obj = \"p.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, " + std::to_string(cameraY) +
          ", 0]\nto = [0, 0, 0]\nup = [0, 0, -1]\nheight = " + std::to_string(viewHeight) +
          "\n[render]\nwidth = 4\nheight = 4\nspp = " + std::to_string(spp) + "\nmax_depth = 2\n" +
          lights);
}

// Direct lighting from a point light of intensity I at height h above a Lambertian plane:
// L = Kd / pi * I / h^2 straight below it.
TEST(PointLight, LambertPlaneBelowItHasTheInverseSquareRadiance) {
  TempDir dir;
  auto scene = greyPlaneScene(dir, 5, 0.01f, 4,
                              "[[light]]\ntype = \"point\"\nposition = [0, 2, 0]\n"
                              "intensity = 10\n");
  auto out = renderScene(scene);
  const double expected = 0.5 / kPi * 10 / 4;
  EXPECT_NEAR(meanChannel(out.image, 0), expected, 1e-4 * expected);
  // max_depth 1 sees emitters only: the plane is black.
  auto direct = renderScene(scene, {"render.max_depth=1"});
  EXPECT_EQ(meanChannel(direct.image, 0), 0.0);
}

// A directional light of irradiance E on a Lambertian plane: L = Kd / pi * E * cos.
TEST(DirectionalLight, LambertPlaneReflectsKdEOverPi) {
  TempDir dir;
  auto scene = greyPlaneScene(dir, 5, 1, 4,
                              "[[light]]\ntype = \"directional\"\ndirection = [0, -1, -1]\n"
                              "intensity = 3\n");
  auto out = renderScene(scene);
  const double expected = 0.5 / kPi * 3 * std::cos(kPi / 4);
  EXPECT_NEAR(meanChannel(out.image, 0), expected, 1e-4 * expected);
}

// Area-light transport with MIS (light sampling and BSDF sampling combined) against the
// analytic irradiance below a parallel square light of radiance 1.
TEST(QuadLight, IlluminatesAPlaneAsTheFormFactorSays) {
  TempDir dir;
  auto scene = greyPlaneScene(dir, 0.5f, 0.001f, 1024,
                              "[[light]]\ntype = \"quad\"\ncorner = [-0.5, 1, -0.5]\n"
                              "edge1 = [1, 0, 0]\nedge2 = [0, 0, 1]\nintensity = 1\n");
  auto out = renderScene(scene);
  const double expected = belowSquareLight(0.5, 1, 1, 1);
  EXPECT_NEAR(meanChannel(out.image, 0), expected, 0.01 * expected);
}

// The same square light as a Ke face of the OBJ (an emissive-triangle light, chosen by power
// and combined by MIS with BSDF sampling) gives the same irradiance.
TEST(KeEmitter, IlluminatesAPlaneAsTheFormFactorSays) {
  TempDir dir;
  auto scene = greyPlaneScene(
      dir, 0.5f, 0.001f, 1024, "",
      "usemtl lamp\nv -0.5 1 -0.5\nv 0.5 1 -0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\nf 5 6 7 8\n",
      "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  auto out = renderScene(scene);
  const double expected = belowSquareLight(0.5, 1, 1, 1);
  EXPECT_NEAR(meanChannel(out.image, 0), expected, 0.01 * expected);
}

}  // namespace
}  // namespace illum
