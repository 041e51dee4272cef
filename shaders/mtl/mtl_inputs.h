// The MTL values the interpretation needs, as plain data (so shaders/ stays independent of the
// parser). src/scene fills one per material from its lossless record.
#pragma once

#include <string>

#include "core/math.h"

namespace illum {

struct MtlInputs {
  bool hasKa = false, hasKd = false, hasKs = false, hasKe = false, hasTf = false;
  Vec3f Ka{0.0f}, Kd{0.0f}, Ks{0.0f}, Ke{0.0f}, Tf{1.0f};
  bool hasIllum = false;
  float illum = 0;
  bool hasNs = false, hasNi = false, hasD = false, hasTr = false;
  float Ns = 0, Ni = 1, d = 1, Tr = 0;
  bool dHalo = false;
  bool hasMapKd = false;
  bool hasRefl = false;  // a `refl` sphere map or cube face
  // map_d, map_Tr (map_Tr: d × (1 − map) when there is no map_d, obj-mtl-spec.md §4.8).
  bool hasMapD = false, hasMapTr = false;
  // PBR extension (obj-mtl-spec.md §4.5, §4.8).
  bool hasPr = false, hasPm = false, hasPs = false, hasPc = false, hasPcr = false, hasAniso = false,
       hasAnisor = false;
  float Pr = 0, Pm = 0, Ps = 0, Pc = 0, Pcr = 0, aniso = 0, anisor = 0;
  bool hasMapPr = false, hasMapPm = false, hasMapPs = false, hasMapRMA = false, hasMapORM = false;
  // Other maps the blender policy reads differently (map_Ks as specular, map_Ns as roughness,
  // bump as a normal map).
  bool hasMapKs = false, hasMapNs = false, hasBump = false, hasNorm = false, hasMapKe = false;

  // The keys that select the metal/rough model under the physical policy, as written
  // ("Pr, map_Pm"); empty when there are none.
  std::string pbrKeys() const {
    std::string out;
    auto add = [&](bool has, const char* name) {
      if (has) out += (out.empty() ? "" : ", ") + std::string(name);
    };
    add(hasPr, "Pr");
    add(hasPm, "Pm");
    add(hasPs, "Ps");
    add(hasPc, "Pc");
    add(hasPcr, "Pcr");
    add(hasAniso, "aniso");
    add(hasAnisor, "anisor");
    add(hasMapPr, "map_Pr");
    add(hasMapPm, "map_Pm");
    add(hasMapPs, "map_Ps");
    add(hasMapRMA, "map_RMA");
    add(hasMapORM, "map_ORM");
    return out;
  }
};

}  // namespace illum
