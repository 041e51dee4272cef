// The metal/rough model's lobes (shaders/lobes/principled_*.h, shaders/mtl/principled.h):
// sampling against the pdf (chi-square), directional albedo against an independent
// quadrature, sample weights against closed forms, the Kulla-Conty tables, and white furnaces.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>

#include "chi2.h"
#include "lobes/bsdf.h"
#include "mtl/illum_table.h"

namespace illum {
namespace {

using testing::chi2Test;
constexpr double kSignificance = 1e-3;

Vec3f direction(float thetaDegrees, float phiDegrees = 0) {
  const float t = thetaDegrees * kPi / 180, p = phiDegrees * kPi / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// int f cos dwi over the hemisphere by a midpoint rule in (cos theta, phi): independent of
// every sampler (and of the tables, which use visible-normal sampling).
template <class F>
double hemisphereIntegral(F f, int nTheta = 400, int nPhi = 400) {
  double acc = 0;
  for (int i = 0; i < nTheta; ++i) {
    const double ct = (i + 0.5) / nTheta, st = std::sqrt(1 - ct * ct);
    for (int j = 0; j < nPhi; ++j) {
      const double phi = 2 * kPi * (j + 0.5) / nPhi;
      acc += f(Vec3f(float(st * std::cos(phi)), float(st * std::sin(phi)), float(ct)));
    }
  }
  return acc * (2 * kPi) / (double(nTheta) * nPhi);
}

// Single-scattering GGX with F = 1: D G2 / (4 cos theta_o) cos theta_i... written out here from
// the formulas (Walter et al. 2007, Heitz 2014), not through the lobe.
double ggxAlbedoQuadrature(const Vec3f& wo, float alpha) {
  auto lambda = [&](const Vec3f& w) {
    const double c2 = double(w.z) * w.z, t2 = (1 - c2) / c2;
    return 0.5 * (-1 + std::sqrt(1 + double(alpha) * alpha * t2));
  };
  return hemisphereIntegral([&](const Vec3f& wi) {
    const Vec3f h = normalize(wo + wi);
    const double a2 = double(alpha) * alpha, c2 = double(h.z) * h.z;
    const double d = a2 / (kPi * sqr(float(c2 * (a2 - 1) + 1)));
    const double g2 = 1 / (1 + lambda(wo) + lambda(wi));
    return d * g2 / (4 * wo.z);  // f cos_i = D G2 / (4 cos_o cos_i) * cos_i
  });
}

// The tables illum's build computed and linked in (src/tables/) are this build's quadrature,
// bit for bit: nothing drifts between the generator and the code it stands for.
TEST(EnergyTables, BuiltTablesAreTheQuadratureBitForBit) {
  const energy::Tables fresh = energy::computeTables();
  const energy::Tables& built = energy::tables();
  auto same = [](const auto& a, const auto& b) {
    return std::memcmp(a.data(), b.data(), sizeof(a[0]) * a.size()) == 0;
  };
  EXPECT_TRUE(same(fresh.E, built.E));
  EXPECT_TRUE(same(fresh.E5, built.E5));
  EXPECT_TRUE(same(fresh.S, built.S));
  EXPECT_TRUE(same(fresh.Eavg, built.Eavg));
  // And they hold something: a smooth lobe reflects everything, a rough one loses energy.
  EXPECT_GT(built.E[energy::kMu - 1], 0.99f);
  EXPECT_LT(built.E[(energy::kRough - 1) * energy::kMu + energy::kMu / 2], 0.9f);
}

TEST(GgxAlbedo, NormalIncidenceAtAlphaOneIsOneMinusLn2) {
  const double q = ggxAlbedoQuadrature(Vec3f(0, 0, 1), 1.0f);
  std::printf("[ albedo ] GGX alpha 1, normal incidence: quadrature %.5f, 1 - ln 2 = %.5f\n", q,
              1 - std::log(2.0));
  EXPECT_NEAR(q, 1 - std::log(2.0), 1e-3);
}

struct Estimate {
  double mean = 0, se = 0;
};

// Mean and standard error of sample weights (the directional albedo estimator).
template <class S>
Estimate sampleMean(S sample, int n = 100000, uint32_t seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double w = sample(Vec2f(U(rng), U(rng)));
    sum += w;
    sum2 += w * w;
  }
  Estimate e;
  e.mean = sum / n;
  e.se = std::sqrt(std::max(0.0, sum2 / n - e.mean * e.mean) / n);
  return e;
}

// Every microfacet lobe's directional albedo (old GGX and the new one, compensation off)
// matches the quadrature within 4 standard errors, and its VNDF sample weight for F = 1 is the
// closed form G2 / G1.
TEST(GgxAlbedo, EveryMicrofacetLobeMatchesTheQuadrature) {
  for (float alpha : {0.1f, 0.3f, 0.6f, 1.0f}) {
    for (float theta : {0.0f, 45.0f, 75.0f}) {
      const Vec3f wo = direction(theta);
      const double q = ggxAlbedoQuadrature(wo, alpha);
      double worstWeight = 0;
      const Estimate old = sampleMean([&](Vec2f u) {
        LobeSample s;
        if (!microfacet_reflection::sample(wo, u, alpha, microfacet_reflection::Fresnel::One,
                                           Vec3f(1), s))
          return 0.0;
        const double closed = ggx::G2(wo, s.wi, alpha) / ggx::G1(wo, alpha);
        worstWeight = std::max(worstWeight, std::fabs(s.weight.y - closed) / closed);
        return double(s.weight.y);
      });
      principled_specular::Params p;
      p.alpha = {alpha, alpha};
      const Estimate pbr = sampleMean([&](Vec2f u) {
        LobeSample s;
        if (!principled_specular::sample(wo, u, p, s)) return 0.0;
        const double closed = ggx_aniso::G2(wo, s.wi, p.alpha) / ggx_aniso::G1(wo, p.alpha);
        worstWeight = std::max(worstWeight, std::fabs(s.weight.y - closed) / closed);
        return double(s.weight.y);
      });
      std::printf(
          "[ albedo ] alpha %.2f theta %2.0f: quadrature %.4f, GGX %.4f +- %.4f, "
          "principled %.4f +- %.4f, table %.4f\n",
          double(alpha), double(theta), q, old.mean, old.se, pbr.mean, pbr.se,
          double(energy::albedo(wo.z, std::sqrt(alpha))));
      EXPECT_NEAR(old.mean, q, 4 * old.se + 1e-4) << "alpha " << alpha << " theta " << theta;
      EXPECT_NEAR(pbr.mean, q, 4 * pbr.se + 1e-4) << "alpha " << alpha << " theta " << theta;
      EXPECT_LT(worstWeight, 1e-3) << "weights vs G2/G1, alpha " << alpha;
      // The Kulla-Conty table agrees with the quadrature.
      EXPECT_NEAR(energy::albedo(wo.z, std::sqrt(alpha)), q, 5e-3)
          << "table, alpha " << alpha << " theta " << theta;
    }
  }
}

TEST(GgxAniso, IsotropicCaseMatchesTheIsotropicFormulas) {
  const Vec3f wo = direction(40, 20), wi = direction(55, 200);
  const Vec3f h = normalize(wo + wi);
  for (float a : {0.1f, 0.5f, 1.0f}) {
    EXPECT_NEAR(ggx_aniso::D(h, {a, a}), ggx::D(h, a), 1e-4f * ggx::D(h, a));
    EXPECT_NEAR(ggx_aniso::G2(wo, wi, {a, a}), ggx::G2(wo, wi, a), 1e-5f);
  }
}

TEST(PrincipledSpecular, SamplingMatchesPdf) {
  struct Case {
    float ax, ay;
    bool compensate;
  };
  for (const Case& c : {Case{0.3f, 0.3f, false}, Case{0.3f, 0.3f, true}, Case{0.8f, 0.8f, true},
                        Case{0.5f, 0.1f, true}, Case{0.05f, 0.4f, false}}) {
    principled_specular::Params p;
    p.alpha = {c.ax, c.ay};
    p.f0 = Vec3f(0.9f, 0.6f, 0.3f);
    if (c.compensate)
      p.msColor =
          energy::multipleScatterColor(p.f0, energy::lookupAvg(energy::roughnessOf(c.ax, c.ay)));
    for (float theta : {0.0f, 45.0f, 80.0f}) {
      const Vec3f wo = direction(theta, 30);
      auto r = chi2Test(
          [&](Vec2f u, Vec3f* wi) {
            LobeSample s;
            if (!principled_specular::sample(wo, u, p, s)) return false;
            *wi = s.wi;
            const Vec3f f = principled_specular::evalCos(wo, s.wi, p);
            const float pd = principled_specular::pdf(wo, s.wi, p);
            EXPECT_NEAR(s.weight.x, f.x / pd, 1e-4f * std::max(1.0f, f.x / pd));
            return true;
          },
          [&](const Vec3f& wi) { return principled_specular::pdf(wo, wi, p); }, 200000,
          std::min(c.ax, c.ay) < 0.1f ? 30 : 10, std::min(c.ax, c.ay) < 0.1f ? 40 : 20);
      EXPECT_GT(r.pValue, kSignificance)
          << "alpha " << c.ax << "x" << c.ay << " ms " << c.compensate << " theta " << theta
          << " chi2 " << r.statistic;
      EXPECT_NEAR(r.integratedPdf, r.sampledFraction, 0.02);
    }
  }
}

TEST(PrincipledSpecular, IsReciprocal) {
  principled_specular::Params p;
  p.alpha = {0.4f, 0.15f};
  p.f0 = Vec3f(1.0f);
  p.msColor = Vec3f(1.0f);
  const Vec3f a = direction(30, 10), b = direction(65, 140);
  const float fab = principled_specular::evalCos(a, b, p).x / b.z;
  const float fba = principled_specular::evalCos(b, a, p).x / a.z;
  EXPECT_NEAR(fab, fba, 1e-5f * fab);
}

TEST(PrincipledSheen, SamplingMatchesPdfAndAlbedoMatchesTable) {
  for (float theta : {0.0f, 50.0f, 85.0f}) {
    const Vec3f wo = direction(theta);
    auto r = chi2Test(
        [&](Vec2f u, Vec3f* wi) {
          LobeSample s;
          if (!principled_sheen::sample(wo, u, principled_sheen::kRoughness, s)) return false;
          *wi = s.wi;
          return true;
        },
        [&](const Vec3f& wi) { return principled_sheen::pdf(wo, wi); });
    EXPECT_GT(r.pValue, kSignificance) << "theta " << theta;
    const double q = hemisphereIntegral([&](const Vec3f& wi) {
      return principled_sheen::evalCos(wo, wi, principled_sheen::kRoughness);
    });
    std::printf("[ albedo ] sheen r 0.5 theta %2.0f: quadrature %.4f, table %.4f\n", double(theta),
                q, double(energy::sheenAlbedo(wo.z, principled_sheen::kRoughness)));
    EXPECT_NEAR(energy::sheenAlbedo(wo.z, principled_sheen::kRoughness), q, 0.01 + 0.01 * q);
  }
}

MaterialParams pbrMaterial(Vec3f base, float roughness, float metallic) {
  MaterialParams m;
  m.kd = base;
  m.pbr.enabled = true;
  m.pbr.roughness = roughness;
  m.pbr.metallic = metallic;
  return m;
}

// Directional albedo of a whole metal/rough BSDF (delta lobes included): the mean of
// Bsdf::sample weights, with its standard error.
Estimate bsdfAlbedo(const MaterialParams& m, float theta, int channel = 1) {
  SurfaceInteraction c = referenceContext(std::cos(theta * kPi / 180));
  c.tangent = Vec3f(1, 0, 0);
  const Bsdf bsdf = buildBsdf(m, c);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
  return sampleMean(
      [&](Vec2f u) {
        BsdfSample s;
        return bsdf.sample(c.wo, U(rng), u, s) ? double(s.weight[channel]) : 0.0;
      },
      200000);
}

// A chi-square test of the assembled BSDF (all four lobes, anisotropic), through Bsdf::sample.
TEST(PrincipledBsdf, SamplingMatchesPdf) {
  MaterialParams m = pbrMaterial(Vec3f(0.7f, 0.5f, 0.3f), 0.5f, 0.3f);
  m.pbr.sheen = 0.5f;
  m.pbr.clearcoat = 0.6f;
  m.pbr.clearcoatRoughness = 0.3f;
  m.pbr.aniso = 0.7f;
  m.pbr.anisoRotation = 0.1f;
  for (float theta : {10.0f, 60.0f}) {
    SurfaceInteraction c = referenceContext(std::cos(theta * kPi / 180));
    c.tangent = Vec3f(1, 0, 0);
    const Bsdf bsdf = buildBsdf(m, c);
    ASSERT_EQ(bsdf.lobeCount(), 4);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(0.0f, 0x1.fffffep-1f);
    auto r = chi2Test(
        [&](Vec2f u, Vec3f* wi) {
          BsdfSample s;
          if (!bsdf.sample(c.wo, U(rng), u, s)) return false;
          *wi = s.wi;
          return true;
        },
        [&](const Vec3f& wi) { return bsdf.evalAll(c.wo, wi).pdf; });
    EXPECT_GT(r.pValue, kSignificance) << "theta " << theta << " chi2 " << r.statistic;
  }
}

// White furnace with compensation: a white metal reflects 1 +- 2% at every roughness and angle
// (single scattering alone loses up to 69%).
TEST(PrincipledFurnace, WhiteMetalReturnsOneAtEveryRoughness) {
  for (float roughness : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
    for (float theta : {0.0f, 45.0f, 70.0f}) {
      MaterialParams m = pbrMaterial(Vec3f(1.0f), roughness, 1.0f);
      const Estimate on = bsdfAlbedo(m, theta);
      m.pbr.compensate = false;
      const Estimate off = bsdfAlbedo(m, theta);
      std::printf(
          "[ furnace ] white metal Pr %.2f theta %2.0f: %.4f +- %.4f (single scattering "
          "%.4f)\n",
          double(roughness), double(theta), on.mean, on.se, off.mean);
      EXPECT_NEAR(on.mean, 1.0, 0.02) << "Pr " << roughness << " theta " << theta;
    }
  }
}

TEST(PrincipledFurnace, WhiteDielectricNeverExceedsOne) {
  for (float roughness : {0.0f, 0.1f, 0.3f, 0.6f, 1.0f}) {
    for (float theta : {0.0f, 45.0f, 80.0f}) {
      MaterialParams m = pbrMaterial(Vec3f(1.0f), roughness, 0.0f);
      const Estimate plain = bsdfAlbedo(m, theta);
      m.pbr.sheen = 1;
      m.pbr.clearcoat = 1;
      m.pbr.clearcoatRoughness = 0.2f;
      const Estimate layered = bsdfAlbedo(m, theta);
      std::printf("[ furnace ] white dielectric Pr %.1f theta %2.0f: %.4f, + sheen + coat %.4f\n",
                  double(roughness), double(theta), plain.mean, layered.mean);
      EXPECT_LE(plain.mean, 1.0 + 4 * plain.se + 2e-3) << "Pr " << roughness << " theta " << theta;
      EXPECT_GE(plain.mean, 0.97) << "Pr " << roughness << " theta " << theta;
      EXPECT_LE(layered.mean, 1.0 + 4 * layered.se + 2e-3)
          << "Pr " << roughness << " theta " << theta;
    }
  }
}

// map_Tr (obj-mtl-spec.md §4.8): d × (1 − map) without map_d, which wins over it as d wins over
// Tr; info's notes say which (map_Tr was parsed and dropped without a word). Blender's importer
// reads no map_Tr.
TEST(MtlInterpretation, MapTrNotesSayWhichDissolveMapIsUsed) {
  auto notes = [](const MtlInputs& in, Policy policy) {
    std::string all;
    for (const std::string& n : interpretMtl(in, policy).notes) all += n + "; ";
    return all;
  };
  MtlInputs in;
  in.hasKd = in.hasIllum = true;
  in.illum = 1;
  in.hasMapTr = true;
  EXPECT_NE(notes(in, Policy::Physical).find("map_Tr: d x (1 - map_Tr)"), std::string::npos)
      << notes(in, Policy::Physical);
  EXPECT_NE(notes(in, Policy::Blender).find("map_Tr ignored"), std::string::npos)
      << notes(in, Policy::Blender);
  in.hasMapD = true;
  EXPECT_NE(notes(in, Policy::Physical).find("map_d and map_Tr both given: map_d wins"),
            std::string::npos)
      << notes(in, Policy::Physical);
  EXPECT_EQ(notes(in, Policy::Physical).find("d x (1 - map_Tr)"), std::string::npos);
}

// Tr alone making a material invisible (d = 1 - Tr = 0) is a warning, which render prints:
// exporters that write Tr as opacity (spec §4.2) made objects vanish with a note in illum info
// only. A partial Tr, or a d given beside it, says nothing of the kind.
TEST(MtlInterpretation, TrThatMakesAMaterialInvisibleIsAWarning) {
  auto warnings = [](float tr, bool withD) {
    MtlInputs in;
    in.hasKd = in.hasIllum = true;
    in.illum = 1;
    in.hasTr = true;
    in.Tr = tr;
    in.hasD = withD;
    std::string all;
    for (const std::string& w : interpretMtl(in, Policy::Physical).warnings) all += w + "; ";
    return all;
  };
  EXPECT_NE(warnings(1.0f, false).find("Tr 1 makes it invisible (d = 1 - Tr = 0)"),
            std::string::npos)
      << warnings(1.0f, false);
  EXPECT_EQ(warnings(0.5f, false).find("invisible"), std::string::npos);
  EXPECT_EQ(warnings(1.0f, true).find("invisible"), std::string::npos);
}

TEST(PrincipledModel, ParametersFromTheMtlKeys) {
  MtlInputs in;
  in.hasKd = true;
  in.Kd = Vec3f(0.8f, 0.1f, 0.1f);
  in.hasPr = in.hasPm = true;
  in.Pr = 0.4f;
  in.Pm = 1;
  in.hasIllum = true;
  in.illum = 8;
  const MaterialInterpretation i = interpretMtl(in);
  EXPECT_TRUE(i.params.pbr.enabled);
  EXPECT_FLOAT_EQ(i.params.pbr.roughness, 0.4f);
  EXPECT_TRUE(i.params.traceOff);
  EXPECT_NE(i.notes.front().find("Pr, Pm select the metal/rough model"), std::string::npos);
  MtlInputs one = in;
  one.hasPm = false;
  EXPECT_NE(interpretMtl(one).notes.front().find("PBR: Pr selects the metal/rough model"),
            std::string::npos)
      << interpretMtl(one).notes.front();
  EXPECT_NE(i.summary.find("GGX specular"), std::string::npos) << i.summary;
  // No P* key: the illum table, as before.
  MtlInputs plain;
  plain.hasKd = true;
  plain.Kd = Vec3f(0.5f);
  EXPECT_FALSE(interpretMtl(plain).params.pbr.enabled);
  // Under blender, everything is a Principled BSDF; Ns 250 -> roughness 1 - sqrt(0.25).
  MtlInputs b;
  b.hasNs = true;
  b.Ns = 250;
  b.hasKa = true;
  b.Ka = Vec3f(0.8f);
  b.hasIllum = true;
  b.illum = 3;
  const MaterialParams bp = interpretMtl(b, Policy::Blender).params;
  EXPECT_TRUE(bp.pbr.enabled);
  EXPECT_FLOAT_EQ(bp.pbr.roughness, 0.5f);
  EXPECT_FLOAT_EQ(bp.pbr.metallic, 0.8f);
  EXPECT_FALSE(interpretMtl(in, Policy::Classic).params.pbr.enabled);
}

}  // namespace
}  // namespace illum
