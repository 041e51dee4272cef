// The texture lookup API the renderer calls (DESIGN.md §5, obj-mtl-spec.md §2.6-2.10).
//
// Load time: add() every map once (it goes through the .tx cache and resolves an OIIO
// TextureHandle and the per-map TextureOpt). Render time: each thread gets its Perthread once
// (threadInfo(), e.g. per tile) and calls lookup*() — no allocation, no virtual calls of ours
// (only OIIO's own), no locks. add() must not run concurrently with lookups.
#pragma once

#include <OpenImageIO/texture.h>

#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"
#include "mtl/texture_mapping.h"
#include "scene/mtl_data.h"
#include "texture/texture_cache.h"
#include "texture/texture_info.h"

namespace illum {

// Where a map is looked up: the mesh texcoords (OBJ convention, v up), their screen-space
// derivatives from ray differentials, and the object-space position (only used by `-t`).
struct TexCoord {
  Vec3f uvw{0.0f};
  float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
  Vec3f objectP{0.0f};
};

// A filtered RGBA result. applied = false: `-clamp on` and uv' outside [0,1] (or a failed
// lookup): the map must not apply (rgb = 1, alpha = 1, so multiplying is still harmless).
struct TexColor {
  Vec3f rgb{1.0f};
  float alpha = 1.0f;
  bool applied = false;
};

// A filtered scalar (after `-imfchan` and `-mm`) with its derivatives with respect to the MESH
// u and v (so the renderer can combine them with dP/du, dP/dv). Not applied: value = 1 for
// scalar maps, 0 for decal (δ = 0) and bump (h = 0), derivatives 0.
struct TexScalar {
  float value = 0;
  float ddu = 0, ddv = 0;
  bool applied = false;
};

class Textures {
 public:
  using Perthread = OIIO::TextureSystem::Perthread;

  // Uses `cache` if given (it must outlive this object), else owns a default TextureCache.
  explicit Textures(TextureCache* cache = nullptr);
  ~Textures();
  Textures(const Textures&) = delete;
  Textures& operator=(const Textures&) = delete;

  // Registers a map; returns its id, or -1 when the map is absent (file missing/unreadable:
  // one warning per file). `role` chooses colour vs raw data and the default `-imfchan`.
  int add(const TextureMap& map, TextureRole role, Diagnostics& diagnostics,
          const TextureAddOptions& addOptions = {});
  // Converts the images of maps that add() will be given (TextureCache::prepare), several at
  // once; the add() calls that follow then find them in the cache. Reports nothing.
  void prepare(const std::vector<std::pair<const TextureMap*, TextureRole>>& maps);

  // This thread's lookup state; fetch once per thread (or tile) and pass it to lookups.
  Perthread* threadInfo() const;
  // Lookup state owned by the caller instead of OIIO's thread-local slot. Render threads use
  // these: OIIO 2.4 keys its thread-local slot by the cache's address, so a worker thread that
  // outlives one TextureSystem could be handed its stale state by the next one created at the
  // same address (an ImageCache memory-accounting assertion in test processes).
  struct ThreadInfoDeleter {
    const Textures* owner;
    void operator()(Perthread* p) const { owner->destroyThreadInfo(p); }
  };
  using OwnedThreadInfo = std::unique_ptr<Perthread, ThreadInfoDeleter>;
  OwnedThreadInfo newThreadInfo() const;
  void destroyThreadInfo(Perthread* p) const;

  // RGBA for colour, reflection and normal maps: applies -o -s -t, -clamp, the t flip,
  // -blendu/-blendv, -boost, -texres, map_aat, then -mm on the RGB.
  TexColor lookup(Perthread* thread, int id, const TexCoord& tc) const;
  // The `-imfchan` scalar (scalar, decal, bump, disp maps), -mm applied. Derivatives only when
  // asked (they cost a little).
  TexScalar lookupScalar(Perthread* thread, int id, const TexCoord& tc,
                         bool wantDerivatives = false) const;
  // Bump height h = bm·value (object-space units, spec §2.9) and dh/du, dh/dv (mesh uv). Feed
  // them to mtl::bumpedNormal. With `-bm 0` everything is exactly 0.
  TexScalar lookupHeight(Perthread* thread, int id, const TexCoord& tc) const;
  // Direct image lookup at OIIO (s, t) (t down), no option mapping (reflection maps go through
  // lookupReflection, which applies their options). `blur` is OIIO's blur (a fraction of the
  // image), e.g. from mtl::latLongBlur(sharpness).
  TexColor lookupImage(Perthread* thread, int id, float s, float t, float dsdx, float dtdx,
                       float dsdy, float dtdy, float sblur = 0, float tblur = 0) const;
  // A `refl` lookup at the image coordinates (s, t) (t down) its projection gives for direction
  // `dir`, with the map's options as any map has them (spec §2.7): (s, 1 − t) is its uv, which
  // -o -s -t map (the turbulence is that of `dir`); -clamp on rejects a uv' outside [0,1]
  // (applied = false: the map does not cover that direction); the blur (from `sharpness`, a
  // fraction of the image) scales with -s, -boost narrows it and -blendu/-blendv off drop it
  // along that axis; -mm applies to the RGB. The filter does not wrap where the projection
  // does not: a lat-long map (`latLong`) wraps around in s only, its rows stop at the poles;
  // a cube face wraps in neither (its neighbours are other faces).
  TexColor lookupReflection(Perthread* thread, int id, float s, float t, const Vec3f& dir,
                            bool latLong, float sblur = 0, float tblur = 0) const;

  size_t size() const { return entries_.size(); }
  const TextureInfo& info(int id) const { return entries_[size_t(id)].info; }
  TextureCache& cache() { return *cache_; }
  OIIO::TextureSystem* system() const { return ts_; }

 private:
  // A scalar map with no channel to read (mtl::kAlphaOrOne on an image without alpha): its
  // lookups are not applied, so the value it would replace stays.
  static constexpr int kNoChannel = -2;
  struct Entry {
    TextureInfo info;
    OIIO::TextureSystem::TextureHandle* handle = nullptr;
    OIIO::TextureOpt opt;  // the per-map base options, copied per lookup
    Vec3f scale{1.0f}, offset{0.0f}, turb{0.0f};
    bool clamp = false;
    float mmBase = 0, mmGain = 1, bm = 1;
    int nch = 0;
    int chR = 0, chG = 0, chB = 0, chA = -1;  // channel indices (grey: all 0)
    int scalarCh = -1;                        // -1 = luminance of R,G,B; kNoChannel: none
    float notApplied = 1;                     // scalar value when not applied
  };

  // Texture-space coordinates and derivatives of a lookup; false if -clamp rejects it.
  bool mapCoords(const Entry& e, const TexCoord& tc, float st[6]) const;
  bool fetch(const Entry& e, Perthread* thread, OIIO::TextureOpt& opt, const float st[6], int first,
             int n, float* out, float* dds, float* ddt) const;
  // The colour and alpha of e's channels at st (-mm applied when `remap`); not applied when the
  // lookup fails.
  TexColor colorAt(const Entry& e, Perthread* thread, OIIO::TextureOpt& opt, const float st[6],
                   bool remap) const;

  std::unique_ptr<TextureCache> ownedCache_;
  TextureCache* cache_ = nullptr;
  OIIO::TextureSystem* ts_ = nullptr;
  std::vector<Entry> entries_;
  std::set<std::string> warnedFiles_;
};

}  // namespace illum
