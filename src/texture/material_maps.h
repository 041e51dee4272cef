// Which registered texture maps a material uses (ids from Textures::add, -1 = none). Plain data
// shared by the executable (src/integrators/material_textures.h) and the imaging module.
#pragma once

#include <array>

namespace illum {

// Texture ids of one material's maps (-1: none).
struct MaterialMaps {
  int ka = -1, kd = -1, ks = -1, ke = -1, ns = -1, d = -1, decal = -1, bump = -1, norm = -1,
      disp = -1;
  // The metal/rough model's maps: each multiplies its value (Pr, Pm, Ps); the packed maps are
  // raw RGB, map_RMA (R roughness, G metallic) and map_ORM (G roughness, B metallic).
  int pr = -1, pm = -1, ps = -1, rma = -1, orm = -1;
  float normalStrength = 1;  // `-bm` on a normal map (obj-mtl-spec.md §4.4)
  bool any = false;          // any map that changes shading at hits
  // `d` is map_Tr, a transparency map (obj-mtl-spec.md §4.8, no map_d): d × (1 − value).
  bool dFromTr = false;
};

// A material's `refl`: one lat-long sphere map or six cube faces.
struct ReflectionMap {
  int sphere = -1;
  std::array<int, 6> cube{-1, -1, -1, -1, -1, -1};  // MtlMaterial::reflCube order
  float sharpness = 60;
};

}  // namespace illum
