// The quadrature behind the energy-compensation tables (common/energy_compensation.h): what
// each table holds and how it is integrated. The tables are computed once, when illum is built
// (src/tables/make_energy_tables.cpp writes them as constants): at 32 x 32 entries of 4,096
// samples each they took about 0.25 s of CPU at the start of every render that used them, a
// third of lookdev's first pass (issue #10). Tests compare the built tables with this code.
//   E(mu, r)   directional albedo of single-scattering GGX with F = 1 (alpha = r^2),
//   E5(mu, r)  the same weighted by (1 - cos theta_d)^5, so that the albedo of a Schlick lobe is
//              F0 (E - E5) + E5 exactly (Schlick is affine in F0; Karis 2013's split),
//   Eavg(r)    2 int E(mu) mu dmu, integrated from the interpolated table itself so that the
//              compensation lobe is exactly normalised against the lookups,
//   S(mu, r)   directional albedo of the Charlie sheen lobe (principled_sheen.h).
// Rows are in perceptual roughness r = sqrt(alpha), which spaces the rapid change near alpha 0.
#pragma once

#include <algorithm>
#include <array>

#include "common/microfacet_aniso.h"
#include "core/math.h"

namespace illum::energy {

inline constexpr int kMu = 32, kRough = 32;

struct Tables {
  std::array<float, kMu * kRough> E{}, E5{}, S{};
  std::array<float, kRough> Eavg{};
};

inline float tableMu(int i) { return std::max(float(i) / (kMu - 1), 1e-3f); }
inline float tableRough(int j) { return std::max(float(j) / (kRough - 1), 1e-3f); }

// Sheen (Estevez & Kulla 2017, "Production Friendly Microfacet Sheen BRDF"): the "Charlie"
// distribution with the visibility term of Neubelt & Pettineo 2013. F = 1.
namespace sheen {
inline float D(float cosThetaM, float r) {
  const float inv = 1 / std::max(r, 0.07f);
  const float sin2 = std::max(0.0f, 1 - cosThetaM * cosThetaM);
  return (2 + inv) * std::pow(sin2, 0.5f * inv) * kInv2Pi;
}
inline float V(float cosO, float cosI) { return 1 / (4 * (cosI + cosO - cosI * cosO)); }
// f * cos for unit weight.
inline float evalCos(const Vec3f& wo, const Vec3f& wi, float r) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3f wm = normalize(wo + wi);
  return D(wm.z, r) * V(wo.z, wi.z) * wi.z;
}
}  // namespace sheen

inline Tables computeTables() {
  Tables t;
  constexpr int n = 64;  // n x n stratified samples per entry
  for (int j = 0; j < kRough; ++j) {
    const float r = tableRough(j), alpha = std::max(r * r, 1e-4f);
    const ggx_aniso::Alpha a{alpha, alpha};
    for (int i = 0; i < kMu; ++i) {
      const float mu = tableMu(i);
      const Vec3f wo(safeSqrt(1 - mu * mu), 0, mu);
      double e = 0, e5 = 0, s = 0;
      const double g1 = ggx_aniso::G1(wo, a);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const Vec2f u((x + 0.5f) / n, (y + 0.5f) / n);
          // GGX by visible normals: the estimator of E is G2 / G1 (F = 1).
          const Vec3f wm = ggx_aniso::sampleVisibleNormal(wo, a, u);
          const Vec3f wi = reflect(wo, wm);
          if (wi.z > 0) {
            const double w = ggx_aniso::G2(wo, wi, a) / g1;
            const double m = 1 - std::clamp(double(dot(wo, wm)), 0.0, 1.0);
            e += w;
            e5 += w * (m * m) * (m * m) * m;
          }
          // Sheen by cosine-weighted directions: f cos / pdf = pi f.
          const float phi = 2 * kPi * u.x, ci = std::sqrt(u.y), si = safeSqrt(1 - u.y);
          const Vec3f wc(si * std::cos(phi), si * std::sin(phi), ci);
          if (ci > 0) s += kPi * sheen::evalCos(wo, wc, r) / ci;
        }
      const double inv = 1.0 / (n * n);
      t.E[size_t(j * kMu + i)] = float(std::min(1.0, e * inv));
      t.E5[size_t(j * kMu + i)] = float(e5 * inv);
      t.S[size_t(j * kMu + i)] = float(s * inv);
    }
  }
  // Eavg from the table's own linear interpolation in mu (midpoint rule, fine).
  for (int j = 0; j < kRough; ++j) {
    constexpr int m = 1024;
    double acc = 0;
    for (int k = 0; k < m; ++k) {
      const float mu = (k + 0.5f) / m;
      const float fi = std::clamp(mu * (kMu - 1), 0.0f, float(kMu - 1));
      const int i0 = std::min(int(fi), kMu - 2);
      const float w = fi - float(i0);
      const float e = t.E[size_t(j * kMu + i0)] * (1 - w) + t.E[size_t(j * kMu + i0 + 1)] * w;
      acc += double(e) * mu;
    }
    t.Eavg[size_t(j)] = float(2 * acc / m);
  }
  return t;
}

}  // namespace illum::energy
