// Texture maps of the materials (obj-mtl-spec.md §2.6-2.10, DESIGN.md §5): registered once at
// load, applied at every hit to the material's values and the shading normal, and the `refl`
// environments seen by escaping specular rays.
//
// The lookups live in the imaging module (src/imaging/imaging_api.h), loaded when the first map
// is registered: a scene without maps never loads it. What is decided per hit before any
// texture work (does the material have maps, does the face have vt) stays here, so untextured
// hits cost no call into the module and textured ones one call for all of their maps.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/diagnostics.h"
#include "imaging/imaging_api.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"
#include "scene/model.h"
#include "texture/material_maps.h"
#include "texture/texture_info.h"

namespace illum {

// The registered maps (what `illum info` lists) and the .tx cache's counters.
class TextureList {
 public:
  size_t size() const { return infos_.size(); }
  const TextureInfo& info(int id) const { return infos_[size_t(id)]; }
  size_t cacheConversions() const;  // .tx files written while loading this scene
  size_t cacheReuses() const;       // maps served from the cache

 private:
  friend class SceneTextures;
  std::vector<TextureInfo> infos_;
  const ImagingApi* api_ = nullptr;
  const TextureSet* set_ = nullptr;
};

class SceneTextures {
 public:
  SceneTextures();
  ~SceneTextures();
  SceneTextures(const SceneTextures&) = delete;
  SceneTextures& operator=(const SceneTextures&) = delete;

  // Registers every map of every material (one warning per unreadable file) and warns once
  // about faces whose material has maps but which have no texture coordinates (the spec skips
  // the maps there). Loads the imaging module if there is any map to register (throws
  // std::runtime_error if it cannot be loaded).
  // The policy decides some slots: under `blender`, map_Ns is the roughness texture, refl the
  // metallic one, bump a normal map and map_d reads the image's alpha (mtl/illum_table.h).
  // `options` decide how images are converted into the .tx cache (not the pixels).
  void load(const Model& model, Diagnostics& diagnostics, Policy policy = kDefaultPolicy,
            const TextureSetOptions& options = {});

  bool anyMaps() const { return anyMaps_; }
  const MaterialMaps& maps(uint32_t material) const { return maps_[material]; }
  // Index of the material's reflection map, or -1.
  int reflectionOf(uint32_t material) const {
    return material < reflectionOf_.size() ? reflectionOf_[material] : -1;
  }
  bool anyDisplacement() const { return anyDisplacement_; }
  const TextureList& textures() const { return list_; }
  // The texture the material registered for `map` (its keyword and file), or -1: one image
  // file may be registered once per use, with other options or channels.
  int textureOf(uint32_t material, const TextureMap& map) const {
    if (material < registered_.size())
      for (const auto& [keyword, id] : registered_[material])
        if (keyword == map.keyword && list_.info(id).resolvedPath == map.resolvedPath) return id;
    return -1;
  }

  // One render thread's lookup state (null when no map was registered).
  struct ThreadDeleter {
    const SceneTextures* owner;
    void operator()(TextureThread* t) const;
  };
  using OwnedThread = std::unique_ptr<TextureThread, ThreadDeleter>;
  OwnedThread newThread() const;

  // Radiance of reflection map `index` in direction `dir`, blurred by its sharpness. *covered
  // becomes false where the map does not apply (`-clamp on` and a uv' outside [0,1]): the ray
  // sees what it would without the map (the environment).
  Vec3f reflectionRadiance(TextureThread* thread, int index, const Vec3f& dir,
                           bool* covered = nullptr) const {
    if (covered) *covered = true;
    return api_->reflectionRadiance(set_, thread, reflections_[size_t(index)], dir, covered);
  }

  // Displaces the mesh for materials with `disp` (src/texture/displacement.h): height = map
  // value after -mm, in object-space units; tessellation rate from `-s`'s w.
  TriangleMesh displace(const TriangleMesh& mesh, Diagnostics& diagnostics) const;

  // For applyMaterialMaps.
  const ImagingApi* api() const { return api_; }
  const TextureSet* set() const { return set_; }

 private:
  const ImagingApi* api_ = nullptr;  // null until the first map is registered
  TextureSet* set_ = nullptr;
  TextureList list_;
  std::vector<MaterialMaps> maps_;
  std::vector<std::vector<std::pair<std::string, int>>> registered_;  // per material: keyword, id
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
void applyMaterialMaps(const SceneTextures& textures, TextureThread* thread,
                       const TriangleMesh& mesh, uint32_t tri, float b1, float b2, const Vec3f& p,
                       const Vec3f& rayDir, float footprintWidth, const CameraRay* differentials,
                       MaterialParams& params, Vec3f& ns, const Vec3f& ng);

// applyMaterialMaps for `count` hits of one material (hits[j].tri all have material
// `material`), in one call: the module looks each map up for all of them in turn. The same
// results as applyMaterialMaps hit by hit.
void applyMaterialMapsBatch(const SceneTextures& textures, TextureThread* thread, uint32_t material,
                            const MapHit* hits, size_t count, MaterialParams* const* params,
                            Vec3f* const* ns);

}  // namespace illum
