// Scene-file lights and the environment against closed forms: a Lambert plane under a spot light
// (E = I cos(theta) / r^2 inside the cone, 0 outside) and under a sphere light
// (E = pi L sin^2(alpha) cos(theta) for a sphere wholly above the horizon), one- and two-sided
// quads, the environment's rotation and intensity, and a chi-square test of environment
// importance sampling against its own pdf.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "film/exr_io.h"
#include "lights/environment.h"
#include "test_scene.h"

namespace illum {
namespace {

using testing::renderScene;
using testing::TempDir;

constexpr float kKd = 0.5f;

// A Kd 0.5 plane of side 8 at y = 0 facing +y, seen from straight above by an orthographic
// camera whose image spans x, z in [-4, 4] (x to the right, -z up): pixel (px, py) looks at
// x = -4 + 8 (px + 0.5) / res, z = -4 + 8 (py + 0.5) / res.
std::string planeScene(const std::string& lights, int res, int spp) {
  return "obj = \"plane.obj\"\n[camera]\ntype = \"orthographic\"\nfrom = [0.0, 10.0, 0.0]\n"
         "to = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nheight = 8.0\n[render]\nwidth = " +
         std::to_string(res) + "\nheight = " + std::to_string(res) +
         "\nspp = " + std::to_string(spp) + "\nmax_depth = 4\n" + lights;
}

void writePlane(const TempDir& dir) {
  dir.write("plane.mtl", "newmtl grey\nKd 0.5 0.5 0.5\nillum 1\n");
  dir.write("plane.obj",
            "mtllib plane.mtl\nusemtl grey\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\n"
            "f 1 4 3 2\n");
}

// The analytic radiance averaged over pixel (px, py)'s footprint (8 x 8 points).
template <typename F>
double pixelMean(int px, int py, int res, F radiance) {
  double sum = 0;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      const double x = -4 + 8 * (px + (i + 0.5) / 8) / res;
      const double z = -4 + 8 * (py + (j + 0.5) / 8) / res;
      sum += radiance(x, z);
    }
  return sum / 64;
}

TEST(Lights, SpotLightOnALambertPlaneIsIntensityTimesCosineOverDistanceSquared) {
  TempDir dir;
  writePlane(dir);
  const double I = 3, h = 2, cone = 40, falloff = 5;
  auto scene =
      dir.write("spot.toml", planeScene("[[light]]\ntype = \"spot\"\nposition = [0.0, 2.0, 0.0]\n"
                                        "direction = [0.0, -1.0, 0.0]\ncone_angle = 40.0\n"
                                        "cone_falloff = 5.0\nintensity = 3.0\n",
                                        64, 16));
  const auto out = renderScene(scene);
  const int res = 64;
  size_t inside = 0, outside = 0;
  for (int py = 0; py < res; ++py)
    for (int px = 0; px < res; ++px) {
      // The cone's half-angle at the pixel's corners: wholly inside the flat part, or wholly
      // outside the cone (the soft edge between is not checked).
      double lo = 90, hi = 0;
      for (int c = 0; c < 4; ++c) {
        const double x = -4 + 8.0 * (px + (c & 1)) / res, z = -4 + 8.0 * (py + (c >> 1)) / res;
        const double angle = std::atan(std::sqrt(x * x + z * z) / h) * 180 / M_PI;
        lo = std::min(lo, angle), hi = std::max(hi, angle);
      }
      const float got = out.image.at(px, py)[1];
      if (hi < cone - falloff - 0.5) {
        const double want = pixelMean(px, py, res, [&](double x, double z) {
          const double r2 = x * x + z * z + h * h;
          return kKd / M_PI * I * (h / std::sqrt(r2)) / r2;
        });
        EXPECT_NEAR(got, want, 0.01 * want) << px << "," << py;
        ++inside;
      } else if (lo > cone + 0.5) {
        EXPECT_EQ(got, 0.0f) << px << "," << py;
        ++outside;
      }
    }
  EXPECT_GT(inside, 250u);
  EXPECT_GT(outside, 1000u);
  // Directly below: E = I / h^2.
  EXPECT_NEAR(out.image.at(32, 32)[0], kKd / M_PI * I / (h * h), 0.01);
}

TEST(Lights, SphereLightOnALambertPlaneIsPiLSinSquaredAlphaCosine) {
  TempDir dir;
  writePlane(dir);
  const double L = 2, R = 0.5, h = 2;
  auto scene = dir.write("sphere.toml",
                         planeScene("[[light]]\ntype = \"sphere\"\nposition = [0.0, 2.0, 0.0]\n"
                                    "radius = 0.5\nintensity = 2.0\n",
                                    32, 256));
  const auto out = renderScene(scene);
  const int res = 32;
  // Rings around the light's foot (the light itself is inside r < 0.7 and is skipped): the
  // mean over each ring against the analytic mean, within the Monte Carlo error.
  const double edges[] = {0.8, 1.4, 2.0, 2.8, 3.8};
  for (int ring = 0; ring + 1 < 5; ++ring) {
    double got = 0, want = 0;
    size_t n = 0;
    for (int py = 0; py < res; ++py)
      for (int px = 0; px < res; ++px) {
        const double x = -4 + 8 * (px + 0.5) / res, z = -4 + 8 * (py + 0.5) / res;
        const double r = std::sqrt(x * x + z * z);
        if (r < edges[ring] || r >= edges[ring + 1]) continue;
        got += out.image.at(px, py)[2];
        want += pixelMean(px, py, res, [&](double x, double z) {
          const double d2 = x * x + z * z + h * h;
          const double sin2Alpha = R * R / d2, cosTheta = h / std::sqrt(d2);
          return kKd / M_PI * (M_PI * L * sin2Alpha * cosTheta);
        });
        ++n;
      }
    ASSERT_GT(n, 20u);
    EXPECT_NEAR(got / n, want / n, 0.015 * want / n) << "ring " << ring;
  }
}

TEST(Lights, AQuadLightsOnlyItsFrontUnlessTwoSided) {
  TempDir dir;
  writePlane(dir);
  // A 1 x 1 quad at y = 2: cross(edge1, edge2) is its front. Facing up (away from the plane)
  // it lights nothing; two-sided it lights the plane as the same quad facing down does.
  const std::string up =
      "corner = [-0.5, 2.0, -0.5]\nedge1 = [0.0, 0.0, 1.0]\n"
      "edge2 = [1.0, 0.0, 0.0]\n";
  const std::string down =
      "corner = [-0.5, 2.0, -0.5]\nedge1 = [1.0, 0.0, 0.0]\n"
      "edge2 = [0.0, 0.0, 1.0]\n";
  auto render = [&](const std::string& name, const std::string& quad) {
    auto scene =
        dir.write(name, planeScene("[[light]]\ntype = \"quad\"\nintensity = 4.0\n" + quad, 16, 64));
    return renderScene(scene).image;
  };
  const ImageRGBA away = render("away.toml", up);
  const ImageRGBA towards = render("towards.toml", down);
  const ImageRGBA both = render("both.toml", up + "two_sided = true\n");
  // The camera above sees the quad over the plane's centre; pixels 10..11 x 7..8 (x in
  // [1, 2], z in [-0.5, 0.5]) see the plane beside it. Their analytic radiance: Kd / pi times
  // the irradiance from the quad, integrated over the quad (40 x 40 points).
  auto irradiance = [](double x, double z) {
    double E = 0;
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const double qx = -0.5 + (i + 0.5) / 40, qz = -0.5 + (j + 0.5) / 40;
        const double dx = qx - x, dz = qz - z, dy = 2, d2 = dx * dx + dy * dy + dz * dz;
        const double cosPlane = dy / std::sqrt(d2), cosQuad = dy / std::sqrt(d2);
        E += 4 * cosPlane * cosQuad / d2 / (40.0 * 40.0);
      }
    return E;
  };
  double want = 0;
  for (int py : {7, 8})
    for (int px : {10, 11})
      want +=
          pixelMean(px, py, 16, [&](double x, double z) { return kKd / M_PI * irradiance(x, z); }) /
          4;
  auto beside = [](const ImageRGBA& im) {
    return (im.at(10, 7)[0] + im.at(11, 7)[0] + im.at(10, 8)[0] + im.at(11, 8)[0]) / 4.0;
  };
  EXPECT_EQ(beside(away), 0.0);
  EXPECT_NEAR(beside(towards), want, 0.03 * want);
  EXPECT_NEAR(beside(both), beside(towards), 0.03 * want);
}

// An 8 x 4 lat-long map whose columns have distinct colours.
Vec3f columnColour(int column) {
  return Vec3f(0.1f * float(column + 1), 0.05f * float(8 - column), 0.3f);
}

void writeColumnMap(const std::filesystem::path& path) {
  ImageRGBA map(8, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      const Vec3f c = columnColour(x);
      float* p = map.at(x, y);
      p[0] = c.x, p[1] = c.y, p[2] = c.z, p[3] = 1;
    }
  ASSERT_EQ(writeExr(path, map, {}), "");
}

TEST(Lights, EnvironmentRotationTurnsTheMapAboutPlusYAndIntensityScalesIt) {
  TempDir dir;
  writeColumnMap(dir.path() / "columns.exr");
  // Something to render, out of sight behind the camera.
  dir.write("speck.obj", "v 0 0 5\nv 0.01 0 5\nv 0 0.01 5\nf 1 2 3\n");
  // The map's centre column looks towards -Z; azimuth phi (towards +X) reads u = 0.5 +
  // phi / 360. The camera looks at phi = 22.5 degrees: column 4's centre.
  const double phi = 22.5 * M_PI / 180;
  auto render = [&](float rotation, float intensity) {
    auto scene = dir.write(
        "env.toml", "obj = \"speck.obj\"\n[camera]\nfrom = [0.0, 0.0, 0.0]\nto = [" +
                        std::to_string(std::sin(phi)) + ", 0.0, " + std::to_string(-std::cos(phi)) +
                        "]\nfov = 1.0\n[render]\nwidth = 4\nheight = 4\nspp = 4\n[environment]\n"
                        "map = \"columns.exr\"\nrotation = " +
                        std::to_string(rotation) + "\nintensity = " + std::to_string(intensity) +
                        "\n");
    return renderScene(scene).image;
  };
  const struct {
    float rotation, intensity;
    int column;
  } cases[] = {{0, 1, 4}, {90, 1, 6}, {-90, 1, 2}, {180, 2, 0}, {45, 0.5f, 5}};
  // Rotation theta turns the map right-handed about +Y (counterclockwise seen from above): what
  // was at azimuth psi (measured from -Z towards +X) is then at psi - theta, so the camera's
  // fixed direction reads the column theta / 45 further on.
  for (const auto& c : cases) {
    const ImageRGBA im = render(c.rotation, c.intensity);
    const Vec3f want = columnColour(c.column) * c.intensity;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(im.at(2, 2)[k], want[k], 1e-4f)
          << "rotation " << c.rotation << " intensity " << c.intensity << " channel " << k;
  }
}

// The regularised upper incomplete gamma function's complement, P(chi2 >= x) for k degrees of
// freedom, by the Wilson-Hilferty approximation (ample for a 1e-3 threshold).
double chiSquarePValue(double x, double k) {
  const double z = (std::cbrt(x / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

TEST(Lights, EnvironmentImportanceSamplingMatchesItsPdf) {
  TempDir dir;
  // A map with a bright sun, a gradient and dark texels, 32 x 16.
  ImageRGBA map(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      float* p = map.at(x, y);
      const float g = 0.05f + 0.5f * float(x) / 32 + (y < 8 ? 0.3f : 0.0f);
      p[0] = g, p[1] = 0.5f * g, p[2] = 0.2f * g, p[3] = 1;
      if (x == 20 && y == 5) p[0] = p[1] = p[2] = 40.0f;
      if (x == 3 && y == 12) p[0] = p[1] = p[2] = 0.0f;
    }
  ASSERT_EQ(writeExr(dir.path() / "sun.exr", map, {}), "");
  Environment env;
  const std::string error = Environment::fromMap(dir.path() / "sun.exr", 1.0f, 30.0f, env);
  ASSERT_TRUE(env.active()) << error;

  // Bins of 2 x 2 texels in the map's own coordinates (directionToUv, so the rotation is
  // undone): inside a texel pdf(direction) * 2 pi^2 sin(theta) is the texel's probability
  // density in (u, v), so the pdf integrated over a bin is exact from a few points per texel.
  constexpr int kU = 16, kV = 8;
  auto binOf = [&](const Vec3f& d) {
    const Vec2f uv = env.directionToUv(d);
    return std::min(kV - 1, int(uv.y * kV)) * kU + std::min(kU - 1, int(uv.x * kU));
  };
  std::vector<double> expected(kU * kV, 0.0);
  double total = 0;
  for (int ty = 0; ty < 16; ++ty)
    for (int tx = 0; tx < 32; ++tx) {
      double mass = 0;
      for (int b = 0; b < 4; ++b)
        for (int a = 0; a < 4; ++a) {
          const Vec2f uv((tx + (a + 0.5f) / 4) / 32, (ty + (b + 0.5f) / 4) / 16);
          const double sinTheta = std::sin(double(uv.y) * M_PI);
          mass += env.pdf(env.uvToDirection(uv)) * 2 * M_PI * M_PI * sinTheta;
        }
      mass /= 16 * 32 * 16;
      expected[size_t((ty / 2) * kU + tx / 2)] += mass;
      total += mass;
    }
  EXPECT_NEAR(total, 1.0, 1e-3) << "the pdf integrates to 1 over the sphere";

  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  constexpr int kSamples = 400000;
  std::vector<double> counts(kU * kV, 0.0);
  int mismatches = 0;
  for (int n = 0; n < kSamples; ++n) {
    Vec3f d, L;
    float pdf = 0;
    ASSERT_TRUE(env.sample({u01(rng), u01(rng)}, &d, &L, &pdf));
    counts[size_t(binOf(d))] += 1;
    // The sample's own pdf and radiance are the direction's (away from the poles, where
    // acos loses the precision of theta and with it of 1 / sin(theta)).
    if (std::fabs(d.y) < 0.99f &&
        (std::fabs(pdf - env.pdf(d)) > 1e-3f * pdf || !(L == env.radiance(d))))
      ++mismatches;
  }
  EXPECT_LE(mismatches, kSamples / 100000);  // a texel edge may round either way

  // Chi-square over the bins expected to hold at least 5 samples; the rest pooled.
  double chi2 = 0, pooledExpected = 0, pooledCount = 0;
  int dof = -1;
  for (size_t b = 0; b < counts.size(); ++b) {
    const double e = expected[b] / total * kSamples;
    if (e < 5) {
      pooledExpected += e, pooledCount += counts[b];
      continue;
    }
    chi2 += (counts[b] - e) * (counts[b] - e) / e;
    ++dof;
  }
  if (pooledExpected >= 5) {
    chi2 += (pooledCount - pooledExpected) * (pooledCount - pooledExpected) / pooledExpected;
    ++dof;
  }
  ASSERT_GT(dof, 60);
  EXPECT_GT(chiSquarePValue(chi2, dof), 1e-3) << "chi2 " << chi2 << " with " << dof << " dof";

  // Importance: the sun's texel is sampled far more densely than the dark corner's neighbours.
  const Vec3f sunDirection = env.uvToDirection({(20 + 0.5f) / 32, (5 + 0.5f) / 16});
  const Vec3f dimDirection = env.uvToDirection({(4 + 0.5f) / 32, (12 + 0.5f) / 16});
  EXPECT_GT(env.pdf(sunDirection), 50 * env.pdf(dimDirection));
}

}  // namespace
}  // namespace illum
