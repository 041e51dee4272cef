// The boundary between the illum executable and its imaging module, libillum_imaging.so
// (issue #7, start-up). Everything that needs OpenImageIO lives in the module: the texture
// system and its .tx cache, the lookups at hits, non-EXR image reading and previews in formats
// other than PNG. PNG previews, the OCIO config and label text are in the lighter display
// module (display_api.h). The executable links neither library; it dlopen()s the
// module the first time a texture map, a non-EXR image, a preview or the OCIO config is
// needed (src/imaging/imaging.h), so `illum --help` or an untextured EXR render never maps
// OIIO's ~250 dependencies. EXR reading and writing stay in the executable, on OpenEXR.
//
// Why a table of functions: the module exports exactly one C-linkage symbol
// (kImagingEntryPoint), which returns this table after checking the caller's ABI version and
// layout fingerprint; nothing else is exported (version script), so the module's own copies of
// illum code can never bind to the executable's or vice versa. The module is built from the
// same sources by the same compiler in the same build, so the table may pass C++ types
// (std::string, TriangleMesh, ...); the fingerprint catches a stale module left from another
// build.
//
// Hot path: a texture lookup is never a call across this boundary. The executable calls
// applyMaps once per hit whose material has maps, or applyMapsBatch once per group of hits
// sharing a material (the module then does every lookup of every map with direct calls into
// OIIO), reflectionRadiance once per ray that escapes into a `refl` map; untextured hits cost
// no call at all (integrators/material_textures.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/diagnostics.h"
#include "core/math.h"
#include "core/temp_files.h"
#include "film/image.h"
#include "film/preview.h"
#include "mtl/illum_table.h"
#include "scene/camera.h"
#include "scene/model.h"
#include "scene/mtl_data.h"
#include "texture/material_maps.h"
#include "texture/texture_info.h"

namespace illum {

// Opaque to the executable, defined by the module.
struct TextureSet;     // the registered maps of one scene (an OIIO TextureSystem + .tx cache)
struct TextureThread;  // one render thread's lookup state

// A hit whose material has maps: mesh triangle `tri` at barycentrics (b1, b2), position p,
// geometric normal ng, reached along rayDir. Footprint: `differentials` (camera rays before any
// scattering) or else a ray cone of width footprintWidth (see applyMaterialMaps).
struct MapHit {
  const TriangleMesh* mesh = nullptr;
  uint32_t tri = 0;
  float b1 = 0, b2 = 0;
  Vec3f p{0.0f}, rayDir{0.0f}, ng{0.0f};
  float footprintWidth = 0;
  const CameraRay* differentials = nullptr;
};

// What readImage learnt about the file besides its pixels.
struct ImageFileInfo {
  int channels = 0;
  bool floatPixels = false;  // stored as floating point (else integer: display-encoded)
};

struct PreviewRequest {
  std::string display;  // empty = the config's default display
  std::string view;     // empty = the display's default view
  bool alpha = true;    // see film/preview.h
};
// The writers' options for a request (the process-wide OCIO config).
inline PreviewOptions previewOptions(const PreviewRequest& r) {
  PreviewOptions o;
  o.display = r.display;
  o.view = r.view;
  o.alpha = r.alpha;
  return o;
}

// The live page's HTTP server (illum lookdev --serve): a GET answer, and server-sent events.
struct HttpReply {
  int status = 200;
  std::string contentType = "text/plain";
  std::string body;
};
struct LiveServerHandlers {
  // GET `path` (no query string) -> the reply (status 404 for unknown paths).
  std::function<HttpReply(const std::string& path)> get;
  // The event stream at `eventPath`: waits up to timeoutMs for an event newer than *version;
  // returns its data and sets *version, or "" when there was none (a keep-alive is sent).
  std::function<std::string(uint64_t* version, int timeoutMs)> nextEvent;
  std::string eventPath = "/events";
};
struct LiveServer;  // opaque, defined by the module

inline constexpr uint32_t kImagingAbiVersion = 10;
inline constexpr const char* kImagingEntryPoint = "illum_imaging_module";

struct ImagingApi {
  uint32_t abiVersion;
  uint64_t fingerprint;  // imagingFingerprint() of the module's build

  // --- Textures. A TextureSet is used by one scene; add() must not run during lookups.
  TextureSet* (*createTextureSet)(const TextureSetOptions&);
  void (*destroyTextureSet)(TextureSet*);
  // As Textures::prepare: the maps' images converted into the cache, several at once, before
  // their addTexture calls (a scene's first render).
  void (*prepareTextures)(TextureSet*,
                          const std::vector<std::pair<const TextureMap*, TextureRole>>&);
  // As Textures::add: the id, or -1 (with one warning per unreadable file).
  int (*addTexture)(TextureSet*, const TextureMap&, TextureRole, Diagnostics&,
                    const TextureAddOptions&);
  const TextureInfo& (*textureInfo)(const TextureSet*, int id);
  size_t (*textureConversions)(const TextureSet*);  // .tx files written for this set
  size_t (*textureReuses)(const TextureSet*);       // lookups served from the cache
  TextureThread* (*createThread)(const TextureSet*);
  void (*destroyThread)(const TextureSet*, TextureThread*);
  // Every map of `maps` at one hit (see applyMaterialMaps in integrators/material_textures.h).
  void (*applyMaps)(const TextureSet*, TextureThread*, const MaterialMaps& maps, const MapHit& hit,
                    MaterialParams& params, Vec3f& ns);
  // applyMaps for `count` hits of materials with these same maps, map by map (each texture's
  // lookups consecutive, so that OIIO's per-thread tile cache hits); the same results.
  void (*applyMapsBatch)(const TextureSet*, TextureThread*, const MaterialMaps& maps,
                         const MapHit* hits, size_t count, MaterialParams* const* params,
                         Vec3f* const* ns);
  // Radiance of a material's `refl` map in direction `dir`, blurred by its sharpness, its
  // options applied. *covered (if given) is set to false where `-clamp on` keeps the map off
  // that direction (and left alone elsewhere).
  Vec3f (*reflectionRadiance)(const TextureSet*, TextureThread*, const ReflectionMap&,
                              const Vec3f& dir, bool* covered);
  // The mesh with every material's `disp` applied (perMaterial[i].disp;
  // src/texture/displacement.h).
  TriangleMesh (*displace)(const TextureSet*, const TriangleMesh&,
                           const std::vector<MaterialMaps>& perMaterial, Diagnostics&);

  // --- Images (any format OIIO reads; "" on success, else a message naming the file). RGBA as
  // stored (no colour conversion); grey is copied to R, G, B; a missing alpha is 1.
  std::string (*readImage)(const std::filesystem::path&, ImageRGBA&, ImageFileInfo*);
  // film/preview.h writePreview with the process-wide OCIO config.
  std::string (*writePreview)(const std::filesystem::path&, const ImageRGBA&,
                              const PreviewRequest&);

  // --- HTTP (cpp-httplib): serves `handlers` on host:port (port 0: any free one) from its own
  // threads until stopLiveServer. Null with *error when it cannot listen.
  LiveServer* (*startLiveServer)(const std::string& host, int port,
                                 const LiveServerHandlers& handlers, std::string* error);
  int (*liveServerPort)(const LiveServer*);
  void (*stopLiveServer)(LiveServer*);

  // --- Temporary files: the module's TemporaryFileGuards (the .tx a texture conversion is
  // writing) register in the executable's registry, which its signal handler empties
  // (core/temp_files.h). Called once, right after the module is loaded.
  void (*shareTemporaryFiles)(const TemporaryFileRegistry&);
};

// A fingerprint of the layouts the table passes, so a module from another build is refused.
constexpr uint64_t imagingFingerprint() {
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint64_t v :
       {uint64_t(kImagingAbiVersion), uint64_t(sizeof(ImagingApi)), uint64_t(sizeof(MapHit)),
        uint64_t(sizeof(MaterialParams)), uint64_t(sizeof(MaterialMaps)),
        uint64_t(sizeof(ReflectionMap)), uint64_t(sizeof(TextureInfo)),
        uint64_t(sizeof(TextureMap)), uint64_t(sizeof(TextureOptions)),
        uint64_t(sizeof(TextureSetOptions)), uint64_t(sizeof(TriangleMesh)),
        uint64_t(sizeof(Diagnostics)), uint64_t(sizeof(ImageRGBA)), uint64_t(sizeof(CameraRay)),
        uint64_t(sizeof(std::string)), uint64_t(sizeof(HttpReply)),
        uint64_t(sizeof(LiveServerHandlers)), uint64_t(sizeof(TemporaryFileRegistry))})
    h = (h ^ v) * 0x100000001b3ull;
  return h;
}

using ImagingEntryFunction = const ImagingApi* (*)(uint32_t abiVersion, uint64_t fingerprint);

}  // namespace illum
