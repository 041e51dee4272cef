// Light selection (LightSet's light-choice distribution): lights at infinity against finite
// lights, whatever the scene's size.
#include <gtest/gtest.h>

#include "lights/light_set.h"

namespace illum {
namespace {

LightDesc quadLight(float intensity) {
  LightDesc d;
  d.type = LightType::Quad;
  d.corner = Vec3f(-0.5f, 2.0f, -0.5f);
  d.edge1 = Vec3f(1.0f, 0.0f, 0.0f);
  d.edge2 = Vec3f(0.0f, 0.0f, 1.0f);
  d.intensity = intensity;
  return d;
}

LightDesc sun(float irradiance) {
  LightDesc d;
  d.type = LightType::Directional;
  d.direction = Vec3f(0.3f, -1.0f, 0.2f);
  d.intensity = irradiance;
  return d;
}

// The probabilities of the lights of each kind, summed.
struct Shares {
  double environment = 0, directional = 0, finite = 0;
};
Shares sharesOf(const LightSet& lights) {
  Shares s;
  for (size_t i = 0; i < lights.size(); ++i) {
    const double p = lights.distribution().probability(i);
    switch (lights.light(i).kind) {
      case LightKind::Environment:
        s.environment += p;
        break;
      case LightKind::Directional:
        s.directional += p;
        break;
      default:
        s.finite += p;
    }
  }
  return s;
}

LightSet lightsIn(float halfSize, std::vector<LightDesc> descs, bool environment) {
  LightSetInputs in;
  in.sceneLights = std::move(descs);
  if (environment) in.environment = Environment::uniform(Vec3f(0.3f));
  in.sceneBounds.extend(Vec3f(-halfSize, -0.01f, -halfSize));
  in.sceneBounds.extend(Vec3f(halfSize, 2.0f, halfSize));
  return LightSet(std::move(in));
}

// A key light and a sky: the key light keeps half of the light samples however large the
// scene is. Weighed by power, the sky's grew with the scene's bounding disk, and a ground
// plane of half-size 500 left the key light 1 sample in some 10^5.
TEST(LightSelection, FiniteLightsKeepTheirShareHoweverLargeTheScene) {
  for (float halfSize : {1.0f, 50.0f, 500.0f}) {
    const LightSet lights = lightsIn(halfSize, {quadLight(12.0f)}, true);
    const Shares s = sharesOf(lights);
    EXPECT_NEAR(s.finite, 0.5, 1e-6) << halfSize;
    EXPECT_NEAR(s.environment, 0.5, 1e-6) << halfSize;
    EXPECT_NEAR(lights.environmentSelection(), 0.5f, 1e-6f) << halfSize;
  }
}

// Two lights at infinity (the sky and a sun) and two finite ones: the finite lights together
// count as one more light at infinity (1/3), split between them by power; the sky and the sun
// share 2/3 by power, their ratio independent of the bounds.
TEST(LightSelection, LightsAtInfinitySplitByPowerAndFiniteOnesByTheirs) {
  Shares small, large;
  for (float halfSize : {1.0f, 500.0f}) {
    const LightSet lights =
        lightsIn(halfSize, {quadLight(12.0f), quadLight(4.0f), sun(3.0f)}, true);
    const Shares s = sharesOf(lights);
    EXPECT_NEAR(s.finite, 1.0 / 3.0, 1e-6) << halfSize;
    EXPECT_NEAR(s.environment + s.directional, 2.0 / 3.0, 1e-6) << halfSize;
    // The brighter quad (two triangles) three times as often as the dimmer one.
    double bright = 0, dim = 0;
    for (size_t i = 0; i < lights.size(); ++i)
      if (lights.light(i).kind == LightKind::Triangle)
        (i < 2 ? bright : dim) += lights.distribution().probability(i);
    EXPECT_NEAR(bright / dim, 3.0, 1e-4) << halfSize;
    (halfSize == 1.0f ? small : large) = s;
  }
  EXPECT_NEAR(small.environment / small.directional, large.environment / large.directional, 1e-4);
  // Without finite lights, or without lights at infinity, the choice is by power as before.
  const Shares onlyInfinite = sharesOf(lightsIn(500.0f, {sun(3.0f)}, true));
  EXPECT_NEAR(onlyInfinite.environment + onlyInfinite.directional, 1.0, 1e-6);
  EXPECT_NEAR(onlyInfinite.environment / onlyInfinite.directional,
              small.environment / small.directional, 1e-4);
  EXPECT_NEAR(sharesOf(lightsIn(500.0f, {quadLight(1.0f)}, false)).finite, 1.0, 1e-6);
}

}  // namespace
}  // namespace illum
