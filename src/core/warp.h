// Sample warps from [0,1)^2 to directions and shapes, with their densities.
#pragma once

#include <cmath>

#include "core/math.h"

namespace illum {

// Concentric disk mapping (Shirley & Chiu 1997).
inline Vec2f squareToDiskConcentric(Vec2f u) {
  float a = 2 * u.x - 1, b = 2 * u.y - 1;
  if (a == 0 && b == 0) return {0, 0};
  float r, phi;
  if (std::fabs(a) > std::fabs(b)) {
    r = a;
    phi = (kPi / 4) * (b / a);
  } else {
    r = b;
    phi = kPi / 2 - (kPi / 4) * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

inline Vec3f squareToCosineHemisphere(Vec2f u) {
  Vec2f d = squareToDiskConcentric(u);
  float z = safeSqrt(1 - d.x * d.x - d.y * d.y);
  return {d.x, d.y, z};
}
inline float cosineHemispherePdf(float cosTheta) { return cosTheta > 0 ? cosTheta * kInvPi : 0; }

inline Vec3f squareToUniformSphere(Vec2f u) {
  float z = 1 - 2 * u.x;
  float r = safeSqrt(1 - z * z);
  float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Uniform direction inside a cone of half-angle acos(cosMax) around +Z.
inline Vec3f squareToUniformCone(Vec2f u, float cosMax) {
  float cosTheta = (1 - u.x) + u.x * cosMax;
  float sinTheta = safeSqrt(1 - cosTheta * cosTheta);
  float phi = 2 * kPi * u.y;
  return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}
inline float uniformConePdf(float cosMax) { return 1 / (2 * kPi * (1 - cosMax)); }

// Uniform barycentrics on a triangle (returns b1, b2; b0 = 1 - b1 - b2).
inline Vec2f squareToTriangle(Vec2f u) {
  float su = std::sqrt(u.x);
  return {1 - su, u.y * su};
}

inline float powerHeuristic(float pdfA, float pdfB) {
  float a = pdfA * pdfA, b = pdfB * pdfB;
  return a + b > 0 ? a / (a + b) : 0;
}

}  // namespace illum
