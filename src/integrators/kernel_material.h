// The lobes of a material as the SIMD diffuse kernel shades it (integrators/diffuse_kernel.h).
#pragma once

#include "core/math.h"

namespace illum {

// Lambert (weight kd), and for `gloss` a GGX reflection lobe (weight ks, roughness alpha, no
// Fresnel factor), with the lobe selection probabilities of the Bsdf the general path builds
// (its weights after the energy rule).
struct KernelMaterial {
  Vec3f kd{0.0f}, ks{0.0f};
  float alpha = 1, pickDiffuse = 1, pickGloss = 0;
  bool gloss = false;
};

}  // namespace illum
