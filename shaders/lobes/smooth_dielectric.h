// Smooth dielectric interface: exact Fresnel reflection and Snell refraction (illum 7), and the
// constant-split variant of illum 6 (reflect Ks, refract 1 - Ks, no Fresnel). Local frame with
// +Z on the side of wo; `eta` = n(other side) / n(wo's side), i.e. Ni when entering, 1/Ni when
// leaving (Ni is relative to the outside, obj-mtl-spec.md §2.5).
#pragma once

#include "common/fresnel.h"
#include "lobes/lobe_sample.h"

namespace illum::dielectric {

// Refracted direction of wo through the +Z interface; false under total internal reflection.
inline bool refract(const Vec3f& wo, float eta, Vec3f* wt) {
  float cosI = wo.z;
  float sin2T = std::max(0.0f, 1 - cosI * cosI) / (eta * eta);
  if (sin2T >= 1) return false;
  float cosT = std::sqrt(1 - sin2T);
  *wt = Vec3f(-wo.x / eta, -wo.y / eta, -cosT);
  return true;
}

struct Split {
  Vec3f reflectWeight;   // of the reflected direction
  Vec3f transmitWeight;  // of the refracted direction (radiance scaling included)
  bool totalInternal = false;
};

// Fresnel split (illum 7): reflection F * ks, transmission (1 - F) * tf.
//
// No 1/eta^2 radiance compression is applied on refraction: it cancels for closed objects seen
// from outside, and MTL objects are often open or dissolved (coverage lets a path leave the
// medium without crossing an interface), where the factor would create energy.
inline Split fresnelSplit(const Vec3f& wo, float eta, const Vec3f& ks, const Vec3f& tf) {
  Split s;
  float F = fresnelDielectric(wo.z, eta);
  s.totalInternal = F >= 1;
  s.reflectWeight = ks * F;
  s.transmitWeight = s.totalInternal ? Vec3f(0.0f) : tf * (1 - F);
  return s;
}

// Constant split (illum 6): reflection ks, transmission (1 - ks) * tf. Under total internal
// reflection the light that cannot leave is reflected too.
inline Split constantSplit(const Vec3f& wo, float eta, const Vec3f& ks, const Vec3f& tf) {
  Split s;
  Vec3f wt;
  s.totalInternal = !refract(wo, eta, &wt);
  Vec3f transmit = (Vec3f(1.0f) - ks) * tf;
  if (s.totalInternal) {
    s.reflectWeight = ks + (Vec3f(1.0f) - ks);
    s.transmitWeight = Vec3f(0.0f);
  } else {
    s.reflectWeight = ks;
    s.transmitWeight = transmit;
  }
  return s;
}

// Chooses reflection or refraction in proportion to the energy each carries, so that for white
// Ks and Tf the choice is exactly Fresnel's F; the returned weight is the branch's weight over
// its probability.
inline bool sample(const Vec3f& wo, float eta, const Split& split, float u, LobeSample& s,
                   bool* transmitted) {
  if (wo.z <= 0) return false;
  float pr = average(split.reflectWeight), pt = average(split.transmitWeight);
  if (pr + pt <= 0) return false;
  float probReflect = pr / (pr + pt);
  s.delta = true;
  if (u < probReflect) {
    s.wi = reflect(wo);
    s.pdf = probReflect;
    s.weight = split.reflectWeight / probReflect;
    *transmitted = false;
    return true;
  }
  Vec3f wt;
  if (!refract(wo, eta, &wt)) return false;
  s.wi = wt;
  s.pdf = 1 - probReflect;
  s.weight = split.transmitWeight / (1 - probReflect);
  *transmitted = true;
  return true;
}

}  // namespace illum::dielectric
