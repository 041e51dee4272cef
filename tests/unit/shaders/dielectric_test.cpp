// Delta lobes cannot be chi-square tested over directions: their directions are checked exactly
// (Snell, mirror, straight on) and their discrete choices against the Fresnel probabilities.
#include <gtest/gtest.h>

#include <random>

#include "chi2.h"
#include "mtl/illum_table.h"

namespace illum {
namespace {

Vec3f direction(float thetaDegrees) {
  float t = thetaDegrees * kPi / 180;
  return {std::sin(t), 0.0f, std::cos(t)};
}

TEST(FresnelDielectric, KnownValues) {
  // Normal incidence: ((n - 1) / (n + 1))^2.
  EXPECT_NEAR(fresnelDielectric(1.0f, 1.5f), 0.04f, 1e-6f);
  // Brewster's angle: p-polarised reflectance vanishes, so F = rs^2 / 2.
  float brewster = std::atan(1.5f);
  float cosI = std::cos(brewster);
  float cosT = 0;
  float F = fresnelDielectric(cosI, 1.5f, &cosT);
  float rs = (cosI - 1.5f * cosT) / (cosI + 1.5f * cosT);
  EXPECT_NEAR(F, 0.5f * rs * rs, 1e-6f);
  // Leaving glass beyond the critical angle: total internal reflection.
  float critical = std::asin(1 / 1.5f);
  EXPECT_EQ(fresnelDielectric(std::cos(critical + 0.01f), 1 / 1.5f), 1.0f);
  EXPECT_LT(fresnelDielectric(std::cos(critical - 0.01f), 1 / 1.5f), 1.0f);
  EXPECT_NEAR(fresnelDielectric(0.0f, 1.5f), 1.0f, 1e-6f);  // grazing
}

TEST(Refraction, ObeysSnellsLaw) {
  for (float eta : {1.5f, 1.0f / 1.5f, 1.33f, 2.4f}) {
    for (float theta : {0.0f, 20.0f, 40.0f, 60.0f, 80.0f}) {
      Vec3f wo = direction(theta), wt;
      bool ok = dielectric::refract(wo, eta, &wt);
      float sinT = std::sin(theta * kPi / 180) / eta;
      if (sinT >= 1) {
        EXPECT_FALSE(ok) << "TIR expected at eta " << eta << " theta " << theta;
        continue;
      }
      ASSERT_TRUE(ok);
      EXPECT_NEAR(length(wt), 1.0f, 1e-5f);
      EXPECT_LT(wt.z, 0.0f);
      EXPECT_NEAR(std::sqrt(wt.x * wt.x + wt.y * wt.y), sinT, 1e-5f);
      EXPECT_LE(wt.x * wo.x, 0.0f);  // on the other side of the normal in the plane
    }
  }
}

// The reflect/refract choice of the illum 7 lobe follows F exactly (binomial tolerance).
TEST(DielectricLobe, ChoosesReflectionWithProbabilityF) {
  MtlInputs in;
  in.hasIllum = true;
  in.illum = 7;
  in.hasKd = true;
  in.Kd = Vec3f(0.0f);
  in.hasKs = true;
  in.Ks = Vec3f(1.0f);
  in.hasNi = true;
  in.Ni = 1.5f;
  const MaterialParams p = interpretMtl(in).params;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  for (bool front : {true, false}) {
    for (float theta : {0.0f, 30.0f, 60.0f, 85.0f}) {
      SurfaceInteraction c;
      c.ns = c.ng = Vec3f(0, 0, 1);
      c.wo = direction(theta);
      c.front = front;
      Bsdf bsdf = buildBsdf(p, c);
      const float F = fresnelDielectric(c.wo.z, front ? 1.5f : 1 / 1.5f);
      const int N = 40000;
      int reflected = 0;
      double energy = 0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        ASSERT_TRUE(bsdf.sample(c.wo, U(rng), {U(rng), U(rng)}, s));
        EXPECT_TRUE(s.isDelta());
        if (!s.isTransmission()) {
          ++reflected;
          EXPECT_NEAR(s.wi.x, -c.wo.x, 1e-5f);
          EXPECT_NEAR(s.wi.z, c.wo.z, 1e-5f);
        }
        energy += s.weight.y;
      }
      double sigma = std::sqrt(F * (1 - F) / N) + 1e-9;
      EXPECT_NEAR(double(reflected) / N, F, 5 * sigma + 1e-6)
          << "front " << front << " theta " << theta;
      EXPECT_NEAR(energy / N, 1.0, 1e-5) << "energy, front " << front << " theta " << theta;
    }
  }
}

TEST(ThinGlassLobe, PassesStraightThroughWithWeightOneMinusD) {
  MtlInputs in;
  in.hasIllum = true;
  in.illum = 4;
  in.hasKd = true;
  in.Kd = Vec3f(1.0f);
  in.hasD = true;
  in.d = 0.3f;
  const MaterialParams p = interpretMtl(in).params;
  SurfaceInteraction c;
  c.ns = c.ng = Vec3f(0, 0, 1);
  c.wo = normalize(Vec3f(0.3f, -0.2f, 0.9f));
  Bsdf bsdf = buildBsdf(p, c);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  const int N = 50000;
  double through = 0, total = 0;
  for (int i = 0; i < N; ++i) {
    BsdfSample s;
    if (!bsdf.sample(c.wo, U(rng), {U(rng), U(rng)}, s)) continue;
    total += s.weight.x;
    if (s.isTransmission()) {
      EXPECT_NEAR(length(s.wi + c.wo), 0.0f, 1e-6f);  // exactly straight on
      through += s.weight.x;
    }
  }
  EXPECT_NEAR(through / N, 0.7, 0.01);
  EXPECT_NEAR(total / N, 1.0, 0.01);  // Kd 1 x d + (1 - d)
}

TEST(ConstantSplitLobe, ReflectsKsAndRefractsTheRest) {
  MtlInputs in;
  in.hasIllum = true;
  in.illum = 6;
  in.hasKd = true;
  in.Kd = Vec3f(0.0f);
  in.hasKs = true;
  in.Ks = Vec3f(0.25f);
  in.hasNi = true;
  in.Ni = 1.5f;
  in.hasTf = true;
  in.Tf = Vec3f(1.0f, 0.5f, 0.0f);
  const MaterialParams p = interpretMtl(in).params;
  SurfaceInteraction c;
  c.ns = c.ng = Vec3f(0, 0, 1);
  c.wo = direction(50);
  c.front = true;
  Bsdf bsdf = buildBsdf(p, c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  const int N = 50000;
  Vec3f reflected(0.0f), transmitted(0.0f);
  for (int i = 0; i < N; ++i) {
    BsdfSample s;
    if (!bsdf.sample(c.wo, U(rng), {U(rng), U(rng)}, s)) continue;
    (s.isTransmission() ? transmitted : reflected) += s.weight;
  }
  const float eta2 = 1.0f;  // no radiance compression (see smooth_dielectric.h)
  EXPECT_NEAR(reflected.x / N, 0.25, 0.01);
  EXPECT_NEAR(transmitted.x / N * eta2, 0.75 * 1.0, 0.01);  // (1 - Ks) Tf, red
  EXPECT_NEAR(transmitted.y / N * eta2, 0.75 * 0.5, 0.01);  // green
  EXPECT_NEAR(transmitted.z / N, 0.0, 1e-6);                // blue filtered out
  // Leaving (Tf applies only on entry) and beyond the critical angle: all reflected.
  c.front = false;
  c.wo = direction(60);
  Bsdf inside = buildBsdf(p, c);
  for (int i = 0; i < 100; ++i) {
    BsdfSample s;
    ASSERT_TRUE(inside.sample(c.wo, U(rng), {U(rng), U(rng)}, s));
    EXPECT_FALSE(s.isTransmission());
    EXPECT_NEAR(s.weight.x, 1.0f, 1e-5f);
  }
}

// Mixture sampling of the assembled BSDFs (several lobes, selection by weight) matches the
// combined pdf that eval() reports.
TEST(Bsdf, MixtureSamplingMatchesCombinedPdf) {
  for (int model : {2, 5}) {
    for (float ns : {10.0f, 200.0f}) {
      MtlInputs in;
      in.hasIllum = true;
      in.illum = float(model);
      in.hasKd = true;
      in.Kd = Vec3f(0.4f);
      in.hasKs = true;
      in.Ks = Vec3f(0.5f);
      in.hasNs = true;
      in.Ns = ns;
      const MaterialParams p = interpretMtl(in).params;
      for (float theta : {10.0f, 60.0f}) {
        SurfaceInteraction c;
        c.ns = c.ng = Vec3f(0, 0, 1);
        c.wo = direction(theta);
        Bsdf bsdf = buildBsdf(p, c);
        auto r = testing::chi2Test(
            [&](Vec2f u, Vec3f* wi) {
              BsdfSample s;
              // Derive the lobe choice from u.x's low bits to keep the 2-D interface.
              float uLobe = std::fmod(u.x * 4096.0f, 1.0f);
              if (!bsdf.sample(c.wo, uLobe, {u.x, u.y}, s)) return false;
              *wi = s.wi;
              return true;
            },
            [&](const Vec3f& wi) {
              float pdf = 0;
              bsdf.eval(c.wo, wi, &pdf);
              return pdf;
            },
            200000, ns > 100 ? 30 : 10, ns > 100 ? 40 : 20, 11);
        EXPECT_GT(r.pValue, 1e-3) << "illum " << model << " Ns " << ns << " theta " << theta
                                  << " chi2 " << r.statistic << " dof " << r.dof;
      }
    }
  }
}

}  // namespace
}  // namespace illum
