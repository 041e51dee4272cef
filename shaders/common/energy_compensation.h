// Multiple-scattering energy compensation for GGX (Kulla & Conty 2017, "Revisiting Physically
// Based Shading at Imageworks"), and the sheen albedo used to layer the base under sheen.
// The tables and their quadrature are in common/energy_tables.h; illum's build computes them
// once and links them in as constants (src/tables/), so no render pays for them.
#pragma once

#include <algorithm>
#include <array>

#include "common/energy_tables.h"
#include "core/math.h"

namespace illum::energy {

// The tables computeTables() gives, built into illum (generated energy_tables.cpp).
const Tables& tables();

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

// The roughness row of a GGX lobe: r = sqrt(alpha). An anisotropic lobe is compensated as the
// isotropic lobe of the same single-scattering albedo, whose alpha is close to the power mean
// ((ax^p + ay^p) / 2)^(1/p) of its widths with p = 1.75: fitted to Monte Carlo albedos of GGX
// with Smith height-correlated masking (azimuth-averaged views, mu 0.5-1, widths 0.03-1), it is
// within a few percent of the matching alpha. The geometric mean (the lobe of the same area) left
// a white metal of Pr 0.6 aniso 1 at 0.68 in a furnace, the root mean square at 1.03.
inline float roughnessOf(float alphaX, float alphaY) {
  if (alphaX == alphaY) return std::sqrt(std::sqrt(std::max(alphaX * alphaY, 0.0f)));
  constexpr float kP = 1.75f;
  const float x = std::max(alphaX, 0.0f), y = std::max(alphaY, 0.0f);
  return std::sqrt(std::pow(0.5f * (std::pow(x, kP) + std::pow(y, kP)), 1 / kP));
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
