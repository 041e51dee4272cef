// The AOVs on analytic scenes (README, Long renders): normal and position of a tilted plane,
// depth of a plane at a known distance, ids from `o` and `usemtl`, and the variance AOV against
// the variance measured over independent renders.
#include <gtest/gtest.h>

#include <cmath>

#include "test_scene.h"

namespace illum {
namespace {

using testing::planeOf;
using testing::renderSceneFilm;
using testing::TempDir;

// A 20 x 20 square through the origin with unit normal (0, sin a, cos a), seen from +Z.
std::string tiltedPlane(float degrees) {
  const float a = degrees * kPi / 180, c = std::cos(a), s = std::sin(a);
  char buf[512];
  // Spanned by (1, 0, 0) and (0, c, -s), which is perpendicular to the normal.
  std::snprintf(buf, sizeof buf, "v -10 %g %g\nv 10 %g %g\nv 10 %g %g\nv -10 %g %g\nf 1 2 3 4\n",
                -10 * c, 10 * s, -10 * c, 10 * s, 10 * c, -10 * s, 10 * c, -10 * s);
  return buf;
}

TEST(Aov, NormalAndPositionOfATiltedPlane) {
  TempDir dir;
  dir.write("plane.obj", tiltedPlane(30));
  const auto scene =
      dir.write("s.toml",
                "obj = \"plane.obj\"\n[camera]\nfrom = [0, 0, 6]\nto = [0, 0, 0]\nfov = 30\n"
                "[render]\nwidth = 24\nheight = 24\nspp = 4\n[environment]\ncolor = [1, 1, 1]\n");
  const auto out = renderSceneFilm(scene, {}, [](RenderSettings& s) {
    s.aovMask = aovBit(Aov::Normal) | aovBit(Aov::Position) | aovBit(Aov::Depth);
  });
  const Vec3f n(0, std::sin(kPi / 6), std::cos(kPi / 6));
  const auto &nx = planeOf(out.image, "N.X"), &ny = planeOf(out.image, "N.Y"),
             &nz = planeOf(out.image, "N.Z");
  const auto &px = planeOf(out.image, "P.X"), &py = planeOf(out.image, "P.Y"),
             &pz = planeOf(out.image, "P.Z"), &depth = planeOf(out.image, "Z");
  ASSERT_EQ(nx.size(), 24u * 24u);
  for (size_t i = 0; i < nx.size(); ++i) {
    EXPECT_NEAR(nx[i], n.x, 1e-5f);
    EXPECT_NEAR(ny[i], n.y, 1e-5f);
    EXPECT_NEAR(nz[i], n.z, 1e-5f);
    // The mean position of a pixel's hits lies on the plane; its distance from the eye is
    // the mean depth up to the curvature of |p - eye| over one pixel.
    const Vec3f p(px[i], py[i], pz[i]);
    EXPECT_NEAR(dot(p, n), 0.0f, 1e-4f);
    EXPECT_NEAR(depth[i], length(p - Vec3f(0, 0, 6)), 1e-3f * depth[i]);
  }
}

TEST(Aov, DepthOfAPlaneAtAKnownDistance) {
  TempDir dir;
  dir.write("plane.obj", tiltedPlane(0));
  const char* body =
      "obj = \"plane.obj\"\n[camera]\n%s\nfrom = [0.3, -0.2, 7.5]\nto = [0.3, -0.2, 0]\n"
      "[render]\nwidth = 15\nheight = 9\nspp = 2\n[environment]\ncolor = [1, 1, 1]\n";
  auto render = [&](const char* camera) {
    char buf[512];
    std::snprintf(buf, sizeof buf, body, camera);
    return renderSceneFilm(dir.write("s.toml", buf), {},
                           [](RenderSettings& s) { s.aovMask = aovBit(Aov::Depth); });
  };
  // Orthographic: the distance from the image plane is 7.5 everywhere.
  const auto ortho = render("type = \"orthographic\"\nheight = 2");
  for (float z : planeOf(ortho.image, "Z")) EXPECT_NEAR(z, 7.5f, 1e-5f);
  // Perspective: the distance from the eye, 7.5 / cos of the angle off axis; the centre pixel
  // straddles the axis, so its mean is 7.5 to within the pixel's small curvature.
  const auto persp = render("fov = 20");
  const auto& z = planeOf(persp.image, "Z");
  EXPECT_NEAR(z[4 * 15 + 7], 7.5f, 2e-3f);
  const float corner = z[0];
  const Camera& cam = persp.scene.renderScene->camera;
  Vec3f o, d;
  cam.primary(0.5f, 0.5f, &o, &d);
  EXPECT_NEAR(corner, 7.5f / std::fabs(d.z), 1e-3f * corner);
}

TEST(Aov, IdsComeFromObjectsAndMaterials) {
  TempDir dir;
  dir.write("m.mtl", "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
  // Right half: group "right side" (no object yet), material red; left half: object "left",
  // material blue.
  dir.write("s.obj",
            "mtllib m.mtl\nv -2 -1 0\nv 0 -1 0\nv 0 1 0\nv -2 1 0\nv 2 -1 0\nv 2 1 0\n"
            "g right side\nusemtl red\nf 2 5 6 3\no left\nusemtl blue\nf 1 2 3 4\n");
  const auto scene = dir.write(
      "s.toml",
      "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n"
      "height = 4\n[render]\nwidth = 8\nheight = 8\nspp = 4\n[environment]\ncolor = [1, 1, 1]\n");
  const auto out = renderSceneFilm(scene, {}, [](RenderSettings& s) {
    s.aovMask = aovBit(Aov::ObjectId) | aovBit(Aov::MaterialId);
  });
  const auto& objects = planeOf(out.image, "objectid");
  const auto& materials = planeOf(out.image, "materialid");
  const auto& names = out.scene.renderMesh().objectNames;
  ASSERT_GE(names.size(), 3u);
  const size_t left = 4 * 8 + 1, right = 4 * 8 + 6, outside = 0;
  EXPECT_EQ(names[size_t(objects[left])], "left");
  EXPECT_EQ(names[size_t(objects[right])], "right side");
  EXPECT_EQ(objects[outside], 0.0f) << "nothing there";
  const auto& mats = out.scene.model.materials;
  EXPECT_EQ(mats[size_t(materials[left]) - 1].name, "blue");
  EXPECT_EQ(mats[size_t(materials[right]) - 1].name, "red");
  EXPECT_EQ(materials[outside], 0.0f);
}

// Over `renders` renders with different seeds: the measured variance of each pixel's mean,
// and the mean of the variance AOV, summed over the pixels.
struct VarianceCheck {
  double measured = 0, estimated = 0;
};
VarianceCheck varianceOverRenders(const std::filesystem::path& scene, const char* sampler,
                                  int renders) {
  const size_t pixels = 64;
  std::vector<double> sum(pixels, 0), sumSq(pixels, 0), aov(pixels, 0);
  for (int k = 0; k < renders; ++k) {
    const auto out = renderSceneFilm(
        scene, {"render.seed=" + std::to_string(100 + k), std::string("render.sampler=") + sampler},
        [](RenderSettings& s) { s.aovMask = aovBit(Aov::Variance); });
    const auto& v = planeOf(out.image, "variance.G");
    for (size_t p = 0; p < pixels; ++p) {
      const double mean = out.image.rgba.pixels[p * 4 + 1];
      sum[p] += mean;
      sumSq[p] += mean * mean;
      aov[p] += v[p];
    }
  }
  VarianceCheck c;
  for (size_t p = 0; p < pixels; ++p) {
    const double m = sum[p] / renders;
    c.measured += (sumSq[p] / renders - m * m) * renders / (renders - 1);
    c.estimated += aov[p] / renders;
  }
  return c;
}

// The variance AOV estimates the variance of the pixel's mean. With independent samples its
// average over independent renders matches the variance of their means, measured directly;
// with the stratified Sobol sampler the samples' spread over n overstates it (the mean
// converges faster than 1/n), so the AOV is then an upper bound.
TEST(Aov, VarianceMatchesTheSpreadOfIndependentRenders) {
  TempDir dir;
  dir.write("m.mtl", "newmtl w\nKd 0.8 0.8 0.8\n");
  dir.write("s.obj", "mtllib m.mtl\nusemtl w\n" + tiltedPlane(50));
  const auto scene = dir.write(
      "s.toml",
      "obj = \"s.obj\"\n[camera]\nfrom = [0, 0, 6]\nto = [0, 0, 0]\nfov = 30\n"
      "[render]\nwidth = 8\nheight = 8\nspp = 8\n"
      "[[light]]\ntype = \"sphere\"\nposition = [1, 3, 3]\nradius = 0.8\nintensity = 20\n");
  const VarianceCheck independent = varianceOverRenders(scene, "independent", 60);
  ASSERT_GT(independent.measured, 0);
  // Over 64 pixels x 60 renders the two agree to a few percent; 15% leaves room for noise
  // while a missing 1/n (a factor of 8) or a per-sample variance would fail by far.
  EXPECT_NEAR(independent.estimated / independent.measured, 1.0, 0.15)
      << independent.estimated << " vs " << independent.measured;
  const VarianceCheck sobol = varianceOverRenders(scene, "sobol", 30);
  EXPECT_GT(sobol.estimated, sobol.measured) << "an upper bound under stratification";
  EXPECT_LT(sobol.measured, independent.measured) << "stratification lowers the real variance";
}

}  // namespace
}  // namespace illum
