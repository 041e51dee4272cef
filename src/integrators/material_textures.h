// Texture maps of the materials (obj-mtl-spec.md §2.6-2.10, DESIGN.md §5): registered once at
// load, applied at every hit to the material's values and the shading normal, and the `refl`
// environments seen by escaping specular rays.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "core/diagnostics.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"
#include "scene/model.h"
#include "texture/textures.h"

namespace illum {

// Texture ids of one material's maps (-1: none).
struct MaterialMaps {
  int ka = -1, kd = -1, ks = -1, ke = -1, ns = -1, d = -1, decal = -1, bump = -1, norm = -1,
      disp = -1;
  float normalStrength = 1;  // `-bm` on a normal map (obj-mtl-spec.md §4.4)
  bool any = false;          // any map that changes shading at hits
};

// A material's `refl`: one lat-long sphere map or six cube faces.
struct ReflectionMap {
  int sphere = -1;
  std::array<int, 6> cube{-1, -1, -1, -1, -1, -1};  // MtlMaterial::reflCube order
  float sharpness = 60;
};

// How much of the surface one pixel covers at a hit: a ray cone (width at the origin and growth
// per unit distance). Texture filter footprints come from it.
struct RayFootprint {
  float width = 0;
  float spread = 0;
};

class SceneTextures {
 public:
  SceneTextures();
  ~SceneTextures();

  // Registers every map of every material (one warning per unreadable file) and warns once
  // about faces whose material has maps but which have no texture coordinates (the spec skips
  // the maps there).
  void load(const Model& model, Diagnostics& diagnostics);

  bool anyMaps() const { return anyMaps_; }
  const MaterialMaps& maps(uint32_t material) const { return maps_[material]; }
  // Index of the material's reflection map, or -1.
  int reflectionOf(uint32_t material) const {
    return material < reflectionOf_.size() ? reflectionOf_[material] : -1;
  }
  bool anyDisplacement() const { return anyDisplacement_; }
  Textures& textures() { return *textures_; }
  const Textures& textures() const { return *textures_; }

  // Radiance of reflection map `index` in direction `dir`, blurred by its sharpness.
  Vec3f reflectionRadiance(Textures::Perthread* thread, int index, const Vec3f& dir) const;

  // Displaces the mesh for materials with `disp` (src/texture/displacement.h): height = map
  // value after -mm, in object-space units; tessellation rate from `-s`'s w.
  TriangleMesh displace(const TriangleMesh& mesh, Diagnostics& diagnostics) const;

 private:
  std::unique_ptr<Textures> textures_;
  std::vector<MaterialMaps> maps_;
  std::vector<int> reflectionOf_;
  std::vector<ReflectionMap> reflections_;
  bool anyMaps_ = false;
  bool anyDisplacement_ = false;
};

// Applies a material's maps at a hit of mesh triangle `tri` (barycentrics b1, b2): colour maps
// multiply (or blend under `decal`), map_Ns scales Ns before the roughness mapping, map_d scales
// d, bump/norm perturb the shading normal `ns` (kept in the hemisphere of `ng`). Faces without
// texture coordinates are left untouched.
//
// Filter footprint: with `differentials` (camera rays before any scattering) the offset rays are
// intersected with the hit's tangent plane (pbrt's approach); otherwise a ray cone of width
// `footprintWidth`, stretched by 1/cos along the projected ray direction.
void applyMaterialMaps(const SceneTextures& textures, Textures::Perthread* thread,
                       const TriangleMesh& mesh, uint32_t tri, float b1, float b2, const Vec3f& p,
                       const Vec3f& rayDir, float footprintWidth, const CameraRay* differentials,
                       MaterialParams& params, Vec3f& ns, const Vec3f& ng);

}  // namespace illum
