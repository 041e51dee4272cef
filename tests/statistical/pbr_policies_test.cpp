// The metal/rough model rendered (white furnaces, analytic cases) and the classic policy
// against the 1995 equations on single-light scenes (DESIGN.md §4, obj-mtl-spec.md §2.3, §4.5).
#include <gtest/gtest.h>

#include <cstdio>

#include "common/energy_compensation.h"
#include "mtl/illum_table.h"
#include "test_scene.h"

namespace illum {
namespace {

using testing::renderScene;
using testing::TempDir;
using testing::uvSphereObj;

constexpr double kSigmas = 4;

struct Stats {
  double mean = 0, se = 0;
};

Stats central(const ImageRGBA& img, int c, float fraction) {
  std::vector<double> v;
  const int x0 = int(img.width * (1 - fraction) / 2), x1 = img.width - x0;
  const int y0 = int(img.height * (1 - fraction) / 2), y1 = img.height - y0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) v.push_back(img.at(x, y)[c]);
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.se = std::sqrt(var / double(v.size() - 1) / double(v.size()));
  return s;
}

// A faceted sphere under a uniform environment of radiance 1 (as illum_models_test.cpp).
ImageRGBA furnace(const std::string& mtl, const std::string& policy = "physical", int spp = 64) {
  TempDir dir;
  dir.write("m.mtl", "newmtl m\n" + mtl);
  dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(1.0f, 48, 24, true, "m"));
  auto scene = dir.write("s.toml",
                         "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\n"
                         "to = [0, 0, 0]\nheight = 2.2\n[render]\nwidth = 32\nheight = 32\nspp = " +
                             std::to_string(spp) + "\nmax_depth = 128\npolicy = \"" + policy +
                             "\"\n[environment]\ncolor = [1, 1, 1]\n");
  return renderScene(scene).image;
}

TEST(PbrFurnace, WhiteMetalReturnsOneAtEveryRoughness) {
  for (float pr : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
    char mtl[96];
    std::snprintf(mtl, sizeof mtl, "Kd 1 1 1\nPm 1\nPr %g\n", double(pr));
    const Stats s = central(furnace(mtl), 1, 0.5f);
    std::printf("[ furnace ] rendered white metal Pr %.2f: %.4f +- %.4f\n", double(pr), s.mean,
                s.se);
    EXPECT_NEAR(s.mean, 1.0, 0.02) << "Pr " << pr;
  }
}

// Anisotropic too: the compensation's roughness row is the isotropic lobe of the same
// single-scattering albedo (energy::roughnessOf). With the geometric mean of the widths a white
// metal of Pr 0.6 aniso 1 reflected 0.68, with their root mean square 1.03.
TEST(PbrFurnace, WhiteAnisotropicMetalReturnsOne) {
  for (float aniso : {0.5f, 1.0f})
    for (float pr : {0.3f, 0.6f, 0.8f, 1.0f}) {
      char mtl[128];
      std::snprintf(mtl, sizeof mtl, "Kd 1 1 1\nPm 1\nPr %g\naniso %g\n", double(pr),
                    double(aniso));
      const Stats s = central(furnace(mtl), 1, 0.5f);
      std::printf("[ furnace ] white metal Pr %.2f aniso %.1f: %.4f +- %.4f\n", double(pr),
                  double(aniso), s.mean, s.se);
      EXPECT_NEAR(s.mean, 1.0, 0.02) << mtl;
    }
}

TEST(PbrFurnace, WhiteDielectricNeverExceedsOne) {
  for (const char* extra : {"", "Ps 1\n", "Pc 1\nPcr 0.3\n", "aniso 0.8\nanisor 0.25\n"}) {
    for (float pr : {0.1f, 0.5f, 1.0f}) {
      char mtl[160];
      std::snprintf(mtl, sizeof mtl, "Kd 1 1 1\nPm 0\nPr %g\n%s", double(pr), extra);
      const Stats s = central(furnace(mtl, "physical", 32), 1, 0.5f);
      EXPECT_LE(s.mean, 1.0 + kSigmas * s.se + 2e-3) << mtl;
    }
  }
}

// The illum table's GGX loses the energy of multiple scattering, but no more than the single-
// scattering albedo says: the central pixels (mu >= 0.6) must reflect at least the table's
// smallest E there (the old test only asked for more than 0.2).
TEST(PbrFurnace, TableGgxLosesOnlyWhatSingleScatteringLoses) {
  for (float ns : {200.0f, 20.0f, 3.0f, 0.0f}) {
    char mtl[128];
    std::snprintf(mtl, sizeof mtl, "illum 5\nKd 0 0 0\nKs 1 1 1\nNs %g\n", double(ns));
    const Stats s = central(furnace(mtl), 1, 0.5f);
    const float r = std::sqrt(alphaFromNs(ns));
    float lowest = 1;
    for (float mu = 0.6f; mu <= 1.0f; mu += 0.01f) lowest = std::min(lowest, energy::albedo(mu, r));
    EXPECT_GE(s.mean, lowest - kSigmas * s.se - 0.01) << "Ns " << ns;
  }
}

const char* kOrthoFront =
    "[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\nto = [0, 0, 0]\nheight = 1\n";
const char* kQuad = "v -5 -5 0\nv 5 -5 0\nv 5 5 0\nv -5 5 0\nf 1 2 3 4\n";

// A camera-facing quad of material `mtl`: the mean centre colour.
Vec3f quadColor(const std::string& mtl, const std::string& extraToml, int spp = 4) {
  TempDir dir;
  dir.write("m.mtl", "newmtl q\n" + mtl);
  dir.write("q.obj", std::string("mtllib m.mtl\nusemtl q\n") + kQuad);
  auto scene =
      dir.write("q.toml", std::string("obj = \"q.obj\"\n") + kOrthoFront +
                              "[render]\nwidth = 8\nheight = 8\nspp = " + std::to_string(spp) +
                              "\n" + extraToml);
  ImageRGBA img = renderScene(scene).image;
  const float* p = img.at(4, 4);
  return {p[0], p[1], p[2]};
}

TEST(PbrAnalytic, SmoothRedMetalReflectsTheEnvironmentTintedRed) {
  const Vec3f c = quadColor("Kd 1 0 0\nPm 1\nPr 0\n", "[environment]\ncolor = [0.5, 0.6, 0.7]\n");
  EXPECT_NEAR(c.x, 0.5f, 1e-5f);
  EXPECT_NEAR(c.y, 0.0f, 1e-6f);
  EXPECT_NEAR(c.z, 0.0f, 1e-6f);
}

TEST(PbrAnalytic, BlackDielectricShowsOnlyTheFresnelOfNi) {
  const Vec3f c = quadColor("Kd 0 0 0\nPm 0\nPr 0\nNi 1.5\n", "[environment]\ncolor = [1, 1, 1]\n");
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], 0.04f, 1e-5f) << "channel " << k;
}

// Classic policy: one directional light of irradiance E from angle theta; the spec's equations
// to 1e-4 (obj-mtl-spec.md §2.3.2).
std::string classicLight(float thetaDegrees, float E) {
  const float t = thetaDegrees * kPi / 180;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "policy = \"classic\"\nambient = 0.2\n[[light]]\ntype = \"directional\"\n"
                "direction = [%.9g, 0, %.9g]\nintensity = %g\n",
                double(-std::sin(t)), double(-std::cos(t)), double(E));
  return buf;
}

TEST(ClassicPolicy, LambertTermMatchesTheEquation) {
  // Ka Ia + Kd (N.L) I = 0.5 x 0.2 + 0.6 x cos 60 x 2.
  const Vec3f c = quadColor("illum 1\nKa 0.5 0.5 0.5\nKd 0.6 0.6 0.6\n", classicLight(60, 2));
  EXPECT_NEAR(c.y, 0.5f * 0.2f + 0.6f * 0.5f * 2, 1e-4f);
}

TEST(ClassicPolicy, PhongHighlightAtItsPeakMatchesTheEquation) {
  // Light along the normal, viewer along the normal: N.H = 1, so S = I whatever Ns is.
  const Vec3f c =
      quadColor("illum 2\nKd 0.3 0.3 0.3\nKs 0.4 0.4 0.4\nNs 50\n", classicLight(0, 1.5f));
  EXPECT_NEAR(c.y, 0.3f * 1.5f + 0.4f * 1.5f, 1e-4f);
  // Off the peak: (N.H)^Ns with H halfway between the light at 40 degrees and the view.
  const Vec3f off = quadColor("illum 2\nKd 0 0 0\nKs 1 1 1\nNs 20\n", classicLight(40, 1));
  EXPECT_NEAR(off.y, std::pow(std::cos(20 * kPi / 180), 20.0f), 1e-4f);
}

TEST(ClassicPolicy, MirrorReflectsKsTimesTheEnvironment) {
  // illum 3, no light: colour = Ks Ir, Ir the environment seen in the mirror direction.
  const Vec3f c = quadColor("illum 3\nKd 0 0 0\nKs 0.8 0.8 0.8\nNs 100\n",
                            "policy = \"classic\"\n[environment]\ncolor = [0.2, 0.4, 0.6]\n");
  EXPECT_NEAR(c.x, 0.8f * 0.2f, 1e-4f);
  EXPECT_NEAR(c.y, 0.8f * 0.4f, 1e-4f);
  EXPECT_NEAR(c.z, 0.8f * 0.6f, 1e-4f);
}

}  // namespace
}  // namespace illum
