// Every lobe's sample() must draw directions distributed as its pdf() says, and the weight it
// returns must equal eval/pdf.
#include <gtest/gtest.h>

#include "chi2.h"
#include "lobes/bsdf.h"
#include "lobes/lambert.h"
#include "lobes/microfacet_reflection.h"

namespace illum {
namespace {

using testing::chi2Test;
// Several tests run; a per-test significance of 1e-3 keeps false alarms rare while a wrong
// sampler (p ~ 1e-20 or less with 2e5 samples) still fails clearly.
constexpr double kSignificance = 1e-3;

Vec3f direction(float thetaDegrees) {
  float t = thetaDegrees * kPi / 180;
  return {std::sin(t), 0.0f, std::cos(t)};
}

// The harness itself must be able to fail: cosine-distributed samples against a uniform
// hemisphere pdf, and a GGX sampler checked against the pdf of another roughness.
TEST(Chi2Harness, RejectsAMismatchedPdf) {
  Vec3f wo = direction(30);
  auto uniform = chi2Test(
      [&](Vec2f u, Vec3f* wi) {
        LobeSample s;
        if (!lambert::sample(wo, u, s)) return false;
        *wi = s.wi;
        return true;
      },
      [&](const Vec3f& wi) { return wi.z > 0 ? kInv2Pi : 0.0f; });
  EXPECT_LT(uniform.pValue, 1e-6);
  auto rough = chi2Test(
      [&](Vec2f u, Vec3f* wi) {
        LobeSample s;
        if (!microfacet_reflection::sample(wo, u, 0.3f, microfacet_reflection::Fresnel::One,
                                           Vec3f(1), s))
          return false;
        *wi = s.wi;
        return true;
      },
      [&](const Vec3f& wi) { return microfacet_reflection::pdf(wo, wi, 0.33f); });
  EXPECT_LT(rough.pValue, 1e-6);
}

TEST(LambertLobe, SamplingMatchesPdf) {
  for (float theta : {0.0f, 45.0f, 85.0f}) {
    Vec3f wo = direction(theta);
    auto r = chi2Test(
        [&](Vec2f u, Vec3f* wi) {
          LobeSample s;
          if (!lambert::sample(wo, u, s)) return false;
          *wi = s.wi;
          return true;
        },
        [&](const Vec3f& wi) { return lambert::pdf(wo, wi); });
    EXPECT_GT(r.pValue, kSignificance) << "theta " << theta << " chi2 " << r.statistic;
    EXPECT_NEAR(r.integratedPdf, 1.0, 1e-3);
  }
}

TEST(MicrofacetLobe, SamplingMatchesPdfOverRoughnessAndAngles) {
  for (float alpha : {0.05f, 0.2f, 0.5f, 1.0f}) {
    for (float theta : {0.0f, 30.0f, 60.0f, 85.0f}) {
      Vec3f wo = direction(theta);
      auto r = chi2Test(
          [&](Vec2f u, Vec3f* wi) {
            LobeSample s;
            if (!microfacet_reflection::sample(wo, u, alpha, microfacet_reflection::Fresnel::One,
                                               Vec3f(1), s))
              return false;
            *wi = s.wi;
            return true;
          },
          [&](const Vec3f& wi) { return microfacet_reflection::pdf(wo, wi, alpha); }, 200000,
          alpha < 0.1f ? 40 : 10, alpha < 0.1f ? 40 : 20);
      EXPECT_GT(r.pValue, kSignificance)
          << "alpha " << alpha << " theta " << theta << " chi2 " << r.statistic << " dof " << r.dof;
      // The pdf integrates to the probability that sample() succeeds (directions below the
      // horizon are rejected).
      EXPECT_NEAR(r.integratedPdf, r.sampledFraction, 0.02)
          << "alpha " << alpha << " theta " << theta;
    }
  }
}

TEST(MicrofacetLobe, SampleWeightIsEvalOverPdf) {
  Vec3f wo = normalize(Vec3f(0.3f, 0.1f, 0.8f));
  for (float alpha : {0.1f, 0.4f, 0.9f}) {
    for (int i = 0; i < 50; ++i) {
      LobeSample s;
      Vec2f u((i + 0.5f) / 50, std::fmod(i * 0.618f, 1.0f));
      if (!microfacet_reflection::sample(wo, u, alpha, microfacet_reflection::Fresnel::Schlick,
                                         Vec3f(0.5f), s))
        continue;
      Vec3f f = microfacet_reflection::evalCos(
          wo, s.wi, alpha, microfacet_reflection::Fresnel::Schlick, Vec3f(0.5f));
      float p = microfacet_reflection::pdf(wo, s.wi, alpha);
      EXPECT_NEAR(s.weight.x, f.x / p, 1e-4f * std::max(1.0f, f.x / p));
    }
  }
}

TEST(MicrofacetLobe, IsReciprocal) {
  for (float alpha : {0.1f, 0.5f}) {
    Vec3f a = normalize(Vec3f(0.4f, 0.2f, 0.7f)), b = normalize(Vec3f(-0.5f, 0.1f, 0.6f));
    Vec3f fab =
        microfacet_reflection::evalCos(a, b, alpha, microfacet_reflection::Fresnel::One, Vec3f(1)) /
        b.z;
    Vec3f fba =
        microfacet_reflection::evalCos(b, a, alpha, microfacet_reflection::Fresnel::One, Vec3f(1)) /
        a.z;
    EXPECT_NEAR(fab.x, fba.x, 1e-5f * fab.x);
  }
}

// White furnace of the combined BSDF: E[weight] is the directional albedo; it may lose energy
// (single-scattering GGX) but never gain any.
TEST(Bsdf, NeverReflectsMoreThanItReceives) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  const Vec3f n(0, 0, 1);
  struct Case {
    Vec3f kd, ks;
    float alpha;
  };
  for (const Case& c : {Case{Vec3f(1), Vec3f(0), 1.0f}, Case{Vec3f(0.5f), Vec3f(0.5f), 0.3f},
                        Case{Vec3f(0), Vec3f(1), 0.05f}, Case{Vec3f(0), Vec3f(1), 0.0f}}) {
    for (float theta : {0.0f, 45.0f, 80.0f}) {
      Vec3f wo = direction(theta);
      Bsdf bsdf(n, n, wo);
      bsdf.add({LobeKind::Lambert, microfacet_reflection::Fresnel::One, c.kd, Vec3f(0), 1});
      bsdf.add(
          {LobeKind::Microfacet, microfacet_reflection::Fresnel::One, c.ks, Vec3f(0), c.alpha});
      bsdf.finalize();
      const int N = 100000;
      double sum = 0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        if (bsdf.sample(wo, U(rng), {U(rng), U(rng)}, s)) sum += s.weight.y;
      }
      double albedo = sum / N;
      EXPECT_LE(albedo, 1.0 + 4 * std::sqrt(1.0 / N)) << "theta " << theta;
      if (isBlack(c.ks)) {
        EXPECT_NEAR(albedo, c.kd.y, 5e-3) << "Lambert albedo";
      }
    }
  }
}

}  // namespace
}  // namespace illum
