// Every MTL illumination model: white furnace, energy bounds, and analytic scenes
// (obj-mtl-spec.md §2.3-2.4, DESIGN.md §4).
#include <gtest/gtest.h>

#include <cstdio>

#include "film/exr_io.h"
#include "lights/environment.h"
#include "test_scene.h"

namespace illum {
namespace {

using testing::renderScene;
using testing::TempDir;
using testing::uvSphereObj;

struct PixelStats {
  double mean = 0, standardError = 0;
  size_t pixels = 0;
};

// Mean of channel c over the central `fraction` of the image, with the standard error of that
// mean estimated from the spread of the (independent) pixel estimates.
PixelStats centralStats(const ImageRGBA& img, int c, float fraction) {
  std::vector<double> v;
  const int x0 = int(img.width * (1 - fraction) / 2), x1 = img.width - x0;
  const int y0 = int(img.height * (1 - fraction) / 2), y1 = img.height - y0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) v.push_back(img.at(x, y)[c]);
  PixelStats s;
  s.pixels = v.size();
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  var /= double(v.size() - 1);
  s.standardError = std::sqrt(var / double(v.size()));
  return s;
}

// A faceted sphere (every facet sees exactly the environment's hemisphere, so a convex white
// material must return exactly 1) under a uniform environment of radiance 1.
ImageRGBA furnace(const std::string& mtl, int spp = 64) {
  TempDir dir;
  dir.write("m.mtl", "newmtl m\n" + mtl);
  dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(1.0f, 48, 24, true, "m"));
  auto scene =
      dir.write("s.toml",
                "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\n"
                "from = [0, 0, 5]\nto = [0, 0, 0]\nheight = 2.2\n[render]\n"
                "width = 32\nheight = 32\nspp = " +
                    std::to_string(spp) + "\nmax_depth = 128\n[environment]\ncolor = [1, 1, 1]\n");
  return renderScene(scene).image;
}

constexpr double kSigmas = 4;

TEST(WhiteFurnace, EachConservingModelReturnsOne) {
  struct Case {
    const char* what;
    const char* mtl;
  };
  for (const Case& c : {
           Case{"illum 1, Kd 1", "illum 1\nKd 1 1 1\n"},
           Case{"illum 5, Ks 1 (mirror)", "illum 5\nKd 0 0 0\nKs 1 1 1\nNs 1e7\n"},
           Case{"illum 7, Ks 1, Tf 1, Ni 1.5", "illum 7\nKd 0 0 0\nKs 1 1 1\nTf 1 1 1\nNi 1.5\n"},
           Case{"illum 4, Kd 1, Ks 0, d 0.3", "illum 4\nKd 1 1 1\nKs 0 0 0\nd 0.3\n"},
           Case{"illum 6, Ks 0.3, Tf 1, Ni 1.33",
                "illum 6\nKd 0 0 0\nKs 0.3 0.3 0.3\nTf 1 1 1\n"
                "Ni 1.33\n"},
           Case{"illum 1, Kd 1, d 0.4", "illum 1\nKd 1 1 1\nd 0.4\n"},
       }) {
    ImageRGBA img = furnace(c.mtl);
    for (int ch = 0; ch < 3; ++ch) {
      PixelStats s = centralStats(img, ch, 0.5f);
      EXPECT_NEAR(s.mean, 1.0, kSigmas * s.standardError + 1e-5)
          << c.what << " channel " << ch << " (SE " << s.standardError << ")";
    }
  }
}

// Smooth-shaded (vn) spheres, rims included: a lossless mirror and an Ni 1 glass return
// exactly the environment in every pixel. Interpolated normals that face away from the viewer
// or mirror it into the face ended paths at the rim (pixels at 0.81-0.88); they are bent as
// validShadingNormal() says.
TEST(WhiteFurnace, SmoothMirrorAndGlassRimsLoseNothing) {
  for (const char* mtl : {"illum 3\nKd 0 0 0\nKs 1 1 1\nNs 1e7\n",
                          "illum 7\nKd 0 0 0\nKs 1 1 1\nTf 1 1 1\nNi 1.0\n"}) {
    TempDir dir;
    dir.write("m.mtl", std::string("newmtl m\n") + mtl);
    dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(1.0f, 48, 24, false, "m"));
    const auto scene = dir.write(
        "s.toml",
        "obj = \"s.obj\"\n[camera]\nfrom = [0, 0, 4]\nto = [0, 0, 0]\nfov = 40\n[render]\n"
        "width = 64\nheight = 64\nspp = 16\nmax_depth = 64\n[environment]\ncolor = [1, 1, 1]\n");
    const ImageRGBA img = renderScene(scene).image;
    float lowest = 1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) lowest = std::min(lowest, img.at(x, y)[0]);
    EXPECT_NEAR(lowest, 1.0f, 1e-4f) << mtl;
  }
}

TEST(WhiteFurnace, NoModelEverReflectsMoreThanItReceives) {
  for (int model = 0; model <= 10; ++model) {
    // Deliberately over-bright: Kd + Ks > 1, coloured Tf.
    std::string mtl = "illum " + std::to_string(model) +
                      "\nKd 0.7 0.9 0.5\nKs 0.6 0.6 0.9\nTf 0.9 1 0.8\nNs 30\nNi 1.5\n";
    for (const char* extra : {"", "d 0.5\n", "d -halo 0.2\n"}) {
      ImageRGBA img = furnace(mtl + extra, 32);
      for (int ch = 0; ch < 3; ++ch) {
        PixelStats s = centralStats(img, ch, 0.5f);
        EXPECT_LE(s.mean, 1.0 + kSigmas * s.standardError + 1e-5)
            << "illum " << model << " " << extra << " channel " << ch;
      }
    }
  }
}

// GGX loses the energy of multiple scattering between microfacets (single scattering only):
// allowed, but it must never gain. The figures go to the log for the issue note.
TEST(WhiteFurnace, GgxLosesButNeverGainsEnergy) {
  for (float ns : {1e5f, 200.0f, 20.0f, 3.0f, 0.0f}) {
    char mtl[128];
    std::snprintf(mtl, sizeof mtl, "illum 5\nKd 0 0 0\nKs 1 1 1\nNs %g\n", double(ns));
    ImageRGBA img = furnace(mtl);
    PixelStats s = centralStats(img, 1, 0.5f);
    std::printf("[ furnace ] GGX alpha %.4f (Ns %g): %.4f +- %.4f\n", double(alphaFromNs(ns)),
                double(ns), s.mean, s.standardError);
    EXPECT_LE(s.mean, 1.0 + kSigmas * s.standardError + 1e-5) << "Ns " << ns;
    EXPECT_GT(s.mean, 0.2) << "Ns " << ns;  // sanity: a lobe that reflects at all
  }
}

const char* kOrthoFront =
    "[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\nto = [0, 0, 0]\nheight = 1\n";

std::string bigQuad(float z = 0) {
  std::string zs = std::to_string(z);
  return "v -5 -5 " + zs + "\nv 5 -5 " + zs + "\nv 5 5 " + zs + "\nv -5 5 " + zs + "\n";
}

// A dissolved quad (d 0.25, Kd 0.2) in front of a uniform environment of 1: RGB 0.25 x 0.2 +
// 0.75 x 1 = 0.8 and alpha 0.25.
TEST(Dissolve, QuadShowsTheEnvironmentThroughItsCoverage) {
  TempDir dir;
  dir.write("m.mtl", "newmtl veil\nKd 0.2 0.2 0.2\nd 0.25\nillum 1\n");
  dir.write("q.obj", "mtllib m.mtl\nusemtl veil\n" + bigQuad() + "f 1 2 3 4\n");
  auto scene = dir.write("q.toml", std::string("obj = \"q.obj\"\n") + kOrthoFront +
                                       "[render]\nwidth = 24\nheight = 24\nspp = 256\n"
                                       "max_depth = 8\n[environment]\ncolor = [1, 1, 1]\n");
  ImageRGBA img = renderScene(scene).image;
  PixelStats rgb = centralStats(img, 0, 1.0f), alpha = centralStats(img, 3, 1.0f);
  EXPECT_NEAR(rgb.mean, 0.8, kSigmas * rgb.standardError + 1e-5);
  EXPECT_NEAR(alpha.mean, 0.25, kSigmas * alpha.standardError + 1e-5);
  // `Tr` is 1 - d when no d is given.
  dir.write("m.mtl", "newmtl veil\nKd 0.2 0.2 0.2\nTr 0.75\nillum 1\n");
  ImageRGBA tr = renderScene(scene).image;
  PixelStats a2 = centralStats(tr, 3, 1.0f);
  EXPECT_NEAR(a2.mean, 0.25, kSigmas * a2.standardError + 1e-5);
}

// A lat-long environment map with a different colour in every texel.
std::filesystem::path writePatternMap(const TempDir& dir) {
  ImageRGBA map(64, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      float* p = map.at(x, y);
      p[0] = float(x) / 64;
      p[1] = float(y) / 32;
      p[2] = float((x * 7 + y * 3) % 11) / 11;
      p[3] = 1;
    }
  auto path = dir.path() / "sky.exr";
  EXPECT_EQ(writeExr(path, map, {}), "");
  return path;
}

// A perfect mirror (illum 5, Ks 1) shows exactly the environment in the reflected direction.
TEST(Mirror, ShowsTheEnvironmentExactly) {
  TempDir dir;
  auto sky = writePatternMap(dir);
  dir.write("m.mtl", "newmtl mirror\nKd 0 0 0\nKs 1 1 1\nNs 1e8\nillum 5\n");
  for (float tilt : {0.0f, 25.0f}) {
    // The mirror faces +Z turned by `tilt` degrees about +Y.
    float t = tilt * kPi / 180;
    auto rot = [&](float x, float y) {
      return std::to_string(x * std::cos(t)) + " " + std::to_string(y) + " " +
             std::to_string(-x * std::sin(t));
    };
    dir.write("q.obj", "mtllib m.mtl\nusemtl mirror\nv " + rot(-5, -5) + "\nv " + rot(5, -5) +
                           "\nv " + rot(5, 5) + "\nv " + rot(-5, 5) + "\nf 1 2 3 4\n");
    auto scene = dir.write("q.toml", std::string("obj = \"q.obj\"\n") + kOrthoFront +
                                         "[render]\nwidth = 8\nheight = 8\nspp = 4\n"
                                         "[environment]\nmap = \"sky.exr\"\n");
    ImageRGBA img = renderScene(scene).image;
    Environment env;
    const std::string error = Environment::fromMap(sky, 1, 0, env);
    ASSERT_TRUE(env.active()) << error;
    Vec3f n(std::sin(t), 0, std::cos(t));
    Vec3f v(0, 0, 1);
    Vec3f r = reflect(v, n);
    Vec3f expected = env.radiance(normalize(r));
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(img.at(4, 4)[c], expected[c], 1e-6f) << "tilt " << tilt << " channel " << c;
  }
}

// A glass slab (illum 7) in front of a black/white edge shifts the edge sideways by
// t sin(theta - theta_t) / cos(theta_t) (Snell's law) when tilted by theta.
TEST(Refraction, GlassSlabShiftsTheBackgroundAsSnellSays) {
  TempDir dir;
  dir.write("m.mtl",
            "newmtl glass\nKd 0 0 0\nKs 0 0 0\nTf 1 1 1\nNi 1.5\nillum 7\n"
            "newmtl black\nKd 0 0 0\nillum 0\nnewmtl white\nKd 1 1 1\nillum 0\n");
  const float theta = 45 * kPi / 180, thickness = 1;
  // Slab: a box of thickness 1 along its normal, tilted by theta about +Y, centred at z = 1.
  Vec3f n(std::sin(theta), 0, std::cos(theta)), side(std::cos(theta), 0, -std::sin(theta)),
      up(0, 1, 0), c(0, 0, 1.5f);
  auto vtx = [&](float a, float b, float h) {
    Vec3f p = c + side * a + up * b + n * h;
    return "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) +
           "\n";
  };
  std::string obj = "mtllib m.mtl\n";
  const float A = 4, h = thickness / 2;
  for (float hh : {h, -h})
    for (auto [a, b] : {std::pair{-A, -A}, {A, -A}, {A, A}, {-A, A}}) obj += vtx(a, b, hh);
  // Outward-facing faces: front (+n), back (-n), four sides.
  obj += "usemtl glass\nf 1 2 3 4\nf 8 7 6 5\nf 5 6 2 1\nf 6 7 3 2\nf 7 8 4 3\nf 8 5 1 4\n";
  // Background at z = 0: black for x < 0, white for x > 0, facing +Z.
  obj += "v -6 -6 0\nv 0 -6 0\nv 0 6 0\nv -6 6 0\nv 6 -6 0\nv 6 6 0\n";
  obj += "usemtl black\nf 9 10 11 12\nusemtl white\nf 10 13 14 11\n";
  dir.write("s.obj", obj);
  const int W = 400;
  auto scene = dir.write("s.toml",
                         "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\n"
                         "to = [0, 0, 0]\nheight = 0.02\n[render]\nwidth = " +
                             std::to_string(W) + "\nheight = 4\nspp = 4\nmax_depth = 16\n");
  ImageRGBA img = renderScene(scene).image;
  // 400 x 4 pixels with a visible height of 0.02: the width spans x in [-1, 1].
  // Find the edge: the first column (left to right) brighter than half the right side.
  const float right = img.at(W - 1, 2)[0];
  ASSERT_GT(right, 0.5f);
  int edge = -1;
  for (int x = 0; x < W; ++x)
    if (img.at(x, 2)[0] > 0.5f * right) {
      edge = x;
      break;
    }
  const float thetaT = std::asin(std::sin(theta) / 1.5f);
  const float shift = thickness * std::sin(theta - thetaT) / std::cos(thetaT);
  // A ray entering at x leaves displaced by `shift` perpendicular to the ray, towards -x for
  // this tilt, so the edge at x = 0 is seen at x = +shift.
  const float pixel = 2.0f / W;
  const float edgeX = -1 + (float(edge) + 0.5f) * pixel;
  EXPECT_NEAR(edgeX, shift, 2 * pixel) << "edge at column " << edge << ", expected shift " << shift;
}

// `d -halo 0` on a sphere: coverage 0 at the centre, rising to 1 at the rim. Seen along V, the
// front and back surfaces each have d = 1 - |N.V|, so alpha = 1 - (N.V)^2 = r^2.
TEST(Halo, SphereCoverageRisesFromCentreToRim) {
  TempDir dir;
  dir.write("m.mtl", "newmtl halo\nKd 0.5 0.5 0.5\nd -halo 0\nillum 1\n");
  dir.write("s.obj", "mtllib m.mtl\n" + uvSphereObj(1.0f, 96, 48, false, "halo"));
  auto scene = dir.write("s.toml",
                         "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 0, 5]\n"
                         "to = [0, 0, 0]\nheight = 2\n[render]\nwidth = 64\nheight = 64\n"
                         "spp = 256\n[environment]\ncolor = [1, 1, 1]\n");
  ImageRGBA img = renderScene(scene).image;
  auto ringAlpha = [&](float r0, float r1, double* expected) {
    double sum = 0, exp = 0;
    int n = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        float px = -1 + (x + 0.5f) / 32, py = 1 - (y + 0.5f) / 32;
        float r = std::sqrt(px * px + py * py);
        if (r < r0 || r >= r1) continue;
        sum += img.at(x, y)[3];
        exp += r * r;
        ++n;
      }
    *expected = exp / n;
    return sum / n;
  };
  double e0, e1, e2, e3;
  double a0 = ringAlpha(0, 0.15f, &e0), a1 = ringAlpha(0.45f, 0.55f, &e1),
         a2 = ringAlpha(0.75f, 0.85f, &e2), a3 = ringAlpha(0.93f, 0.98f, &e3);
  EXPECT_NEAR(a0, e0, 0.02);
  EXPECT_NEAR(a1, e1, 0.03);
  EXPECT_NEAR(a2, e2, 0.03);
  EXPECT_NEAR(a3, e3, 0.04);
  EXPECT_LT(a0, a1);
  EXPECT_LT(a1, a2);
  EXPECT_LT(a2, a3);
}

// illum 10 under an occluder: alpha ~ 1 in the umbra, ~ 0 where the light arrives unblocked,
// and the matte itself is invisible (RGB is what lies behind: here the black background).
TEST(ShadowMatte, AlphaIsTheShadow) {
  TempDir dir;
  dir.write("m.mtl", "newmtl matte\nillum 10\nnewmtl block\nKd 0.5 0.5 0.5\nillum 1\n");
  dir.write("s.obj",
            "mtllib m.mtl\nusemtl matte\nv -4 0 4\nv 4 0 4\nv 4 0 -4\nv -4 0 -4\nf 1 2 3 4\n"
            "usemtl block\nv -0.5 1 0.5\nv 0.5 1 0.5\nv 0.5 1 -0.5\nv -0.5 1 -0.5\nf 5 6 7 8\n");
  // Light travelling down and towards +x: the shadow of the block falls on x in [0.5, 1.5].
  auto scene = dir.write("s.toml",
                         "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0, 5, 0]\n"
                         "to = [0, 0, 0]\nup = [0, 0, -1]\nheight = 4\n[render]\nwidth = 40\n"
                         "height = 40\nspp = 16\n[[light]]\ntype = \"directional\"\n"
                         "direction = [1, -1, 0]\nintensity = 2\n");
  ImageRGBA img = renderScene(scene).image;
  auto pixelAt = [&](float x, float z) {
    int px = int((x + 2) / 4 * 40), py = int((z + 2) / 4 * 40);
    return img.at(px, py);
  };
  EXPECT_GT(pixelAt(1.0f, 0.0f)[3], 0.99f);   // umbra
  EXPECT_LT(pixelAt(-1.5f, 0.0f)[3], 0.01f);  // lit
  EXPECT_LT(pixelAt(1.0f, 1.5f)[3], 0.01f);   // lit, beside the shadow
  EXPECT_EQ(pixelAt(-1.5f, 0.0f)[0], 0.0f);   // invisible: the (black) background
  EXPECT_GT(pixelAt(0.0f, 0.0f)[0], 0.0f);    // the block itself is seen and lit
}

// illum 8 (ray trace off) reflects only the environment; illum 3 reflects the scene too.
TEST(RayTraceOff, Illum8MirrorDoesNotReflectNearbyObjects) {
  TempDir dir;
  // A mirror tilted 45 degrees reflects the camera's view (-Z) upwards (+Y), where a red
  // unlit card hangs out of the camera's view.
  dir.write("s.obj",
            "mtllib m.mtl\nusemtl mirror\nv -1 -1 1\nv 1 -1 1\nv 1 1 -1\nv -1 1 -1\nf 1 2 3 4\n"
            "usemtl red\nv -3 3 -3\nv -3 3 3\nv 3 3 3\nv 3 3 -3\nf 5 6 7 8\n");
  auto scene = dir.write("s.toml",
                         "obj = \"s.obj\"\n[camera]\ntype = \"orthographic\"\n"
                         "from = [0, 0, 5]\nto = [0, 0, 0]\nheight = 0.5\n[render]\n"
                         "width = 8\nheight = 8\nspp = 4\n[environment]\n"
                         "color = [0, 0, 1]\n");
  for (int model : {3, 8}) {
    dir.write("m.mtl", "newmtl mirror\nKd 0 0 0\nKs 1 1 1\nNs 1e8\nillum " + std::to_string(model) +
                           "\nnewmtl red\nKd 1 0 0\nillum 0\n");
    ImageRGBA img = renderScene(scene).image;
    const float* p = img.at(4, 4);
    if (model == 3) {
      EXPECT_NEAR(p[0], 1.0f, 1e-5f) << "illum 3 sees the red card";
      EXPECT_NEAR(p[2], 0.0f, 1e-5f);
    } else {
      EXPECT_NEAR(p[0], 0.0f, 1e-5f) << "illum 8 must not see the red card";
      EXPECT_NEAR(p[2], 1.0f, 1e-5f) << "illum 8 sees the environment";
    }
  }
}

}  // namespace
}  // namespace illum
