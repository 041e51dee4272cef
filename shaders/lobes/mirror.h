// Perfect specular reflection: the limit of the microfacet lobe as alpha -> 0.
#pragma once

#include "lobes/microfacet_reflection.h"

namespace illum::mirror {

inline bool sample(const Vec3f& wo, microfacet_reflection::Fresnel kind, const Vec3f& f0,
                   LobeSample& s) {
  if (wo.z <= 0) return false;
  s.wi = reflect(wo);
  s.pdf = 1;
  s.weight = microfacet_reflection::fresnel(kind, f0, wo.z);
  s.delta = true;
  return true;
}

}  // namespace illum::mirror
