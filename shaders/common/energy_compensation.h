// Multiple-scattering energy compensation for GGX (Kulla & Conty 2017, "Revisiting Physically
// Based Shading at Imageworks"), and the sheen albedo used to layer the base under sheen.
//
// Tables, computed by our own quadrature the first time they are used (start of the first
// render, a few tens of milliseconds; never per ray):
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

inline const Tables& tables() {
  static const Tables t = computeTables();
  return t;
}

// Bilinear lookup of a (mu, r) table.
inline float lookup(const std::array<float, kMu * kRough>& table, float mu, float r) {
  const float fi = std::clamp(mu, 0.0f, 1.0f) * (kMu - 1);
  const float fj = std::clamp(r, 0.0f, 1.0f) * (kRough - 1);
  const int i0 = std::min(int(fi), kMu - 2), j0 = std::min(int(fj), kRough - 2);
  const float wi = fi - float(i0), wj = fj - float(j0);
  const float* row0 = &table[size_t(j0 * kMu + i0)];
  const float* row1 = row0 + kMu;
  return (row0[0] * (1 - wi) + row0[1] * wi) * (1 - wj) + (row1[0] * (1 - wi) + row1[1] * wi) * wj;
}

inline float lookupAvg(float r) {
  const auto& t = tables().Eavg;
  const float fj = std::clamp(r, 0.0f, 1.0f) * (kRough - 1);
  const int j0 = std::min(int(fj), kRough - 2);
  const float w = fj - float(j0);
  return t[size_t(j0)] * (1 - w) + t[size_t(j0 + 1)] * w;
}

// The roughness row of a GGX lobe: r = sqrt of the geometric mean of its widths (anisotropic
// lobes are compensated as the isotropic lobe of the same area, an approximation).
inline float roughnessOf(float alphaX, float alphaY) {
  return std::sqrt(std::sqrt(std::max(alphaX * alphaY, 0.0f)));
}

inline float albedo(float mu, float r) { return lookup(tables().E, mu, r); }
inline float albedo5(float mu, float r) { return lookup(tables().E5, mu, r); }
inline float sheenAlbedo(float mu, float r) { return lookup(tables().S, mu, r); }

// Hemispherical average of Schlick's Fresnel, 2 int F(mu) mu dmu = F0 + (1 - F0) / 21.
inline Vec3f schlickAverage(const Vec3f& f0) { return f0 + (Vec3f(1.0f) - f0) * (1.0f / 21); }

// Kulla & Conty's colour of the multiple-scattering lobe: Favg^2 Eavg / (1 - Favg (1 - Eavg)),
// the energy left after every further bounce between microfacets.
inline Vec3f multipleScatterColor(const Vec3f& f0, float eAvg) {
  const Vec3f fa = schlickAverage(f0);
  Vec3f out;
  for (int c = 0; c < 3; ++c) out[c] = fa[c] * fa[c] * eAvg / (1 - fa[c] * (1 - eAvg));
  return out;
}

}  // namespace illum::energy
