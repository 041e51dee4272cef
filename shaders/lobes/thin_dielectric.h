// Thin "fake glass" pass-through (illum 4 and 9, obj-mtl-spec.md §2.3.4): light continues
// straight on, unbent, with weight (1 - d). The reflection lobe of these models is a separate
// microfacet/mirror lobe.
#pragma once

#include "lobes/lobe_sample.h"

namespace illum::thin_dielectric {

inline bool sample(const Vec3f& wo, LobeSample& s) {
  s.wi = -wo;
  s.pdf = 1;
  s.weight = Vec3f(1.0f);
  s.delta = true;
  return true;
}

}  // namespace illum::thin_dielectric
