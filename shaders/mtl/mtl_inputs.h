// The MTL values the interpretation needs, as plain data (so shaders/ stays independent of the
// parser). src/scene fills one per material from its lossless record.
#pragma once

#include "core/math.h"

namespace illum {

struct MtlInputs {
  bool isDefaultMaterial = false;  // faces without (or with an unknown) usemtl
  bool hasKa = false, hasKd = false, hasKs = false, hasKe = false, hasTf = false;
  Vec3f Ka{0.0f}, Kd{0.0f}, Ks{0.0f}, Ke{0.0f}, Tf{1.0f};
  bool hasIllum = false;
  float illum = 0;
  bool hasNs = false, hasNi = false, hasD = false, hasTr = false;
  float Ns = 0, Ni = 1, d = 1, Tr = 0;
  bool dHalo = false;
  bool hasMapKd = false;
  bool hasRefl = false;  // a `refl` sphere map or cube face
};

}  // namespace illum
