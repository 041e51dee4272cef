// Fresnel reflectance terms.
#pragma once

#include <cmath>

#include "core/math.h"

namespace illum {

// Schlick's approximation with per-channel normal-incidence reflectance f0.
inline Vec3f fresnelSchlick(const Vec3f& f0, float cosTheta) {
  float m = clamp01(1 - cosTheta);
  float m5 = (m * m) * (m * m) * m;
  return f0 + (Vec3f(1.0f) - f0) * m5;
}

// Exact unpolarised Fresnel reflectance of a smooth dielectric interface. `cosThetaI` is the
// cosine on the incident side (> 0); `eta` = n_transmitted / n_incident. Returns 1 under total
// internal reflection and writes the cosine of the refracted direction to *cosThetaT.
inline float fresnelDielectric(float cosThetaI, float eta, float* cosThetaT = nullptr) {
  cosThetaI = clamp01(cosThetaI);
  float sin2T = (1 - cosThetaI * cosThetaI) / (eta * eta);
  if (sin2T >= 1) {
    if (cosThetaT) *cosThetaT = 0;
    return 1;
  }
  float cosT = std::sqrt(1 - sin2T);
  if (cosThetaT) *cosThetaT = cosT;
  float rs = (cosThetaI - eta * cosT) / (cosThetaI + eta * cosT);
  float rp = (eta * cosThetaI - cosT) / (eta * cosThetaI + cosT);
  return 0.5f * (rs * rs + rp * rp);
}

}  // namespace illum
