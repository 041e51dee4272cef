// The imaging module (src/imaging/imaging_api.h): the OpenImageIO and OpenColorIO side of
// illum, loaded by the executable on demand. Built as libillum_imaging.so; the only exported
// symbol is illum_imaging_module (see imaging_module.map).
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <exception>

#include "film/preview.h"
#include "imaging/imaging_api.h"
#include "imaging/module/live_server.h"
#include "mtl/bump_mapping.h"
#include "mtl/reflection_map.h"
#include "mtl/texture_mapping.h"
#include "texture/displacement.h"
#include "texture/image_check.h"
#include "texture/textures.h"

namespace illum {

// The opaque types of imaging_api.h. A TextureThread* is an OIIO Perthread*.
struct TextureSet {
  Textures textures;
};

namespace {

Textures::Perthread* perthread(TextureThread* t) {
  return reinterpret_cast<Textures::Perthread*>(t);
}

// Solves dPdu du + dPdv dv = d in the least-squares sense (the uv change of a surface step).
Vec2f uvStep(const Vec3f& dPdu, const Vec3f& dPdv, const Vec3f& d) {
  float a = dot(dPdu, dPdu), b = dot(dPdu, dPdv), c = dot(dPdv, dPdv);
  float det = a * c - b * b;
  if (!(std::fabs(det) > 1e-30f)) return {0, 0};
  float r0 = dot(dPdu, d), r1 = dot(dPdv, d);
  return {(c * r0 - b * r1) / det, (a * r1 - b * r0) / det};
}

TextureSet* createTextureSet(const TextureSetOptions& options) {
  auto* set = new TextureSet();
  set->textures.cache().setUncompressed(options.fastConversion);
  return set;
}
void destroyTextureSet(TextureSet* set) { delete set; }

void prepareTextures(TextureSet* set,
                     const std::vector<std::pair<const TextureMap*, TextureRole>>& maps) {
  set->textures.prepare(maps);
}

int addTexture(TextureSet* set, const TextureMap& map, TextureRole role, Diagnostics& diagnostics,
               const TextureAddOptions& options) {
  return set->textures.add(map, role, diagnostics, options);
}

const TextureInfo& textureInfo(const TextureSet* set, int id) { return set->textures.info(id); }
size_t textureConversions(const TextureSet* set) {
  return const_cast<TextureSet*>(set)->textures.cache().conversions();
}
size_t textureReuses(const TextureSet* set) {
  return const_cast<TextureSet*>(set)->textures.cache().reuses();
}

TextureThread* createThread(const TextureSet* set) {
  return reinterpret_cast<TextureThread*>(set->textures.newThreadInfo().release());
}
void destroyThread(const TextureSet* set, TextureThread* t) {
  set->textures.destroyThreadInfo(perthread(t));
}

// Where a hit's maps are looked up: its texture coordinate with its footprint, and the
// triangle's tangent frame. False without vt (maps skipped, spec §1.5).
struct MapPoint {
  TexCoord tc;
  mtl::TangentFrame frame;
  bool backFacing = false;  // the ray meets the triangle's back (ng was turned to face it)
};

bool mapPoint(const MapHit& hit, MapPoint& out) {
  const TriangleMesh& mesh = *hit.mesh;
  const uint32_t tri = hit.tri;
  const float b1 = hit.b1, b2 = hit.b2;
  const Vec3f &p = hit.p, &rayDir = hit.rayDir, &ng = hit.ng;
  const float footprintWidth = hit.footprintWidth;
  const CameraRay* differentials = hit.differentials;
  const int32_t t0 = mesh.texcoordIndices[3 * tri], t1 = mesh.texcoordIndices[3 * tri + 1],
                t2 = mesh.texcoordIndices[3 * tri + 2];
  if (t0 < 0 || t1 < 0 || t2 < 0) return false;
  const float b0 = 1 - b1 - b2;
  const Vec3f &uv0 = mesh.texcoords[size_t(t0)], &uv1 = mesh.texcoords[size_t(t1)],
              &uv2 = mesh.texcoords[size_t(t2)];
  const Vec3f &p0 = mesh.positions[mesh.indices[3 * tri]],
              &p1 = mesh.positions[mesh.indices[3 * tri + 1]],
              &p2 = mesh.positions[mesh.indices[3 * tri + 2]];
  const mtl::TangentFrame frame =
      mtl::triangleTangentFrame(p0, p1, p2, {uv0.x, uv0.y}, {uv1.x, uv1.y}, {uv2.x, uv2.y});
  out.frame = frame;
  out.backFacing = dot(cross(p1 - p0, p2 - p0), ng) < 0.0f;

  TexCoord& tc = out.tc;
  tc = TexCoord();
  tc.uvw = uv0 * b0 + uv1 * b1 + uv2 * b2;
  tc.objectP = p;
  // Where an offset ray meets the tangent plane of the hit.
  auto onPlane = [&](const Vec3f& o, const Vec3f& d, Vec3f* q) {
    float denom = dot(ng, d);
    if (std::fabs(denom) < 1e-8f) return false;
    *q = o + d * (dot(ng, p - o) / denom);
    return isFinite(*q);
  };
  Vec3f px, py;
  if (differentials && onPlane(differentials->dxOrigin, differentials->dxDirection, &px) &&
      onPlane(differentials->dyOrigin, differentials->dyDirection, &py)) {
    Vec2f dx = uvStep(frame.dPdu, frame.dPdv, px - p);
    Vec2f dy = uvStep(frame.dPdu, frame.dPdv, py - p);
    tc.dudx = dx.x;
    tc.dvdx = dx.y;
    tc.dudy = dy.x;
    tc.dvdy = dy.y;
  } else if (footprintWidth > 0) {
    // The pixel's cone width on the surface, stretched along the projected view direction.
    float cosTheta = std::max(std::fabs(dot(rayDir, ng)), 0.05f);
    Vec3f along = rayDir - ng * dot(rayDir, ng);
    along = lengthSquared(along) > 1e-12f ? normalize(along) : Frame(ng).s;
    Vec3f across = cross(ng, along);
    Vec2f dx = uvStep(frame.dPdu, frame.dPdv, along * (footprintWidth / cosTheta));
    Vec2f dy = uvStep(frame.dPdu, frame.dPdv, across * footprintWidth);
    tc.dudx = dx.x;
    tc.dvdx = dx.y;
    tc.dudy = dy.x;
    tc.dvdy = dy.y;
  }
  return true;
}

// The lookups one hit's maps need, one slot per map kind.
enum MapSlot { kDecal, kKd, kKs, kKe, kNs, kD, kPr, kPm, kPs, kRma, kOrm, kBump, kNorm, kSlots };
struct MapLookup {
  TexColor color;
  TexScalar scalar;
};

// Map `slot`'s texture id, and whether its value is a colour (else a scalar; bump: a height).
int slotTexture(const MaterialMaps& mm, const MaterialParams& m, int slot) {
  const bool pbr = m.pbr.enabled;  // the metal/rough maps apply only to that model
  switch (slot) {
    case kDecal:
      return mm.decal;
    case kKd:
      return mm.kd;
    case kKs:
      return mm.ks;
    case kKe:
      return mm.ke;
    case kNs:
      return mm.ns;
    case kD:
      return mm.d;
    case kPr:
      return pbr ? mm.pr : -1;
    case kPm:
      return pbr ? mm.pm : -1;
    case kPs:
      return pbr ? mm.ps : -1;
    case kRma:
      return pbr ? mm.rma : -1;
    case kOrm:
      return pbr ? mm.orm : -1;
    case kBump:
      return mm.bump;
    case kNorm:
      return mm.norm;
  }
  return -1;
}

MapLookup lookUp(const Textures& tex, Textures::Perthread* thread, int slot, int id,
                 const TexCoord& tc) {
  MapLookup r;
  switch (slot) {
    case kKd:
    case kKs:
    case kKe:
    case kRma:
    case kOrm:
    case kNorm:
      r.color = tex.lookup(thread, id, tc);
      break;
    case kBump:
      r.scalar = tex.lookupHeight(thread, id, tc);
      break;
    default:
      r.scalar = tex.lookupScalar(thread, id, tc);
  }
  return r;
}

// The maps' effect on one hit's material and shading normal, from its lookups (`look[slot]`,
// filled for every slot whose slotTexture is >= 0), in the order the spec composes them.
void applyLookups(const MaterialMaps& mm, const MapPoint& at, const Vec3f& ng,
                  const MapLookup* const* look, MaterialParams& m, Vec3f& ns) {
  // Colour maps multiply K; under a decal they blend: K = map·δ + K·(1 - δ) (spec §2.8).
  float delta = 0;
  if (mm.decal >= 0) {
    const TexScalar& s = look[kDecal]->scalar;
    delta = s.applied ? clamp01(s.value) : 0.0f;
  }
  auto colorMap = [&](int slot, int id, Vec3f& K) {
    if (id < 0) return;
    const TexColor& c = look[slot]->color;
    if (!c.applied) return;  // -clamp on, outside [0,1]: the base material shows through
    K = mm.decal >= 0 ? mtl::decalBlend(c.rgb, K, delta) : K * c.rgb;
  };
  colorMap(kKd, mm.kd, m.kd);
  colorMap(kKs, mm.ks, m.ks);
  if (mm.ke >= 0) {
    const TexColor& c = look[kKe]->color;
    if (c.applied) m.ke = m.ke * c.rgb;
  }
  if (mm.ns >= 0) {
    const TexScalar& s = look[kNs]->scalar;
    if (s.applied) {
      m.ns = std::max(0.0f, m.ns * s.value);
      m.alpha = alphaFromNs(m.ns);
    }
  }
  if (mm.d >= 0) {
    const TexScalar& s = look[kD]->scalar;
    // map_Tr is a transparency: the coverage it gives is 1 − value.
    if (s.applied) m.d = clamp01(m.d * (mm.dFromTr ? 1.0f - s.value : s.value));
  }
  // The metal/rough model's maps multiply their values.
  if (m.pbr.enabled) {
    PbrParams& q = m.pbr;
    auto scalar = [&](int slot, int id, float& v) {
      if (id < 0) return;
      const TexScalar& s = look[slot]->scalar;
      if (s.applied) v = clamp01(v * s.value);
    };
    scalar(kPr, mm.pr, q.roughness);
    scalar(kPm, mm.pm, q.metallic);
    scalar(kPs, mm.ps, q.sheen);
    auto packed = [&](int slot, int id, int roughness, int metallic) {
      if (id < 0) return;
      const TexColor& c = look[slot]->color;
      if (!c.applied) return;
      q.roughness = clamp01(q.roughness * c.rgb[roughness]);
      q.metallic = clamp01(q.metallic * c.rgb[metallic]);
    };
    packed(kRma, mm.rma, 0, 1);
    packed(kOrm, mm.orm, 1, 2);
    // blender: map_Ks is the Specular socket, F0 = 0.08 specular.
    if (q.specularFromKs && mm.ks >= 0) q.dielectricF0 = clamp01(0.08f * average(m.ks));
  }
  const mtl::TangentFrame& frame = at.frame;
  // The relief belongs to the surface's front: seen from behind, a bump is a dent. So the
  // perturbed normal is worked out from the front normal and then turned to the viewer's side,
  // as displacement gives it (turning only the base normal mirrored the relief: bumps seen from
  // behind shaded as bumps). `side` is exactly 1 on front faces.
  const float side = at.backFacing ? -1.0f : 1.0f;
  if (mm.bump >= 0) {
    const TexScalar& h = look[kBump]->scalar;
    if (h.applied) {
      // Shading derivatives: the triangle's dP/du, dP/dv projected onto the plane of the
      // interpolated normal, so that the bumped normal stays smooth across triangles (their
      // cross product would otherwise be the facet normal).
      const Vec3f front = ns * side;
      Vec3f dPdu = frame.dPdu - front * dot(front, frame.dPdu);
      Vec3f dPdv = frame.dPdv - front * dot(front, frame.dPdv);
      ns = mtl::clampToHemisphere(mtl::bumpedNormal(front, dPdu, dPdv, h.ddu, h.ddv) * side, ng);
    }
  }
  if (mm.norm >= 0) {
    const TexColor& c = look[kNorm]->color;
    if (c.applied) {
      Vec3f n = mtl::normalMapStrength(mtl::decodeNormalTexel(c.rgb), mm.normalStrength);
      const Vec3f front = ns * side;
      ns = mtl::clampToHemisphere(mtl::applyNormalMap(front, frame.dPdu, frame.dPdv, n) * side, ng);
    }
  }
}

// The body of integrators/material_textures.cpp applyMaterialMaps (the executable has already
// checked that the material has maps).
void applyMaps(const TextureSet* set, TextureThread* texThread, const MaterialMaps& mm,
               const MapHit& hit, MaterialParams& m, Vec3f& ns) {
  MapPoint at;
  if (!mapPoint(hit, at)) return;
  MapLookup results[kSlots];
  const MapLookup* look[kSlots];
  for (int slot = 0; slot < kSlots; ++slot) {
    look[slot] = &results[slot];
    const int id = slotTexture(mm, m, slot);
    if (id >= 0) results[slot] = lookUp(set->textures, perthread(texThread), slot, id, at.tc);
  }
  applyLookups(mm, at, hit.ng, look, m, ns);
}

// applyMaps for hits that share one material's maps, map by map: all the hits' lookups in one
// texture, then all in the next. OIIO's per-thread micro-cache remembers the last tile or two;
// one hit's lookups alternate between the material's textures and miss it every time, while
// consecutive hits (sorted by material, neighbouring pixels) mostly reuse a tile. The lookups
// are pure, so the results are those of applyMaps, hit by hit.
void applyMapsBatch(const TextureSet* set, TextureThread* texThread, const MaterialMaps& mm,
                    const MapHit* hits, size_t count, MaterialParams* const* params,
                    Vec3f* const* ns) {
  constexpr size_t kChunk = 64;  // on the stack: kSlots x 64 lookups, about 25 KB
  MapPoint at[kChunk];
  bool ok[kChunk];
  MapLookup results[kSlots][kChunk];
  Textures::Perthread* thread = perthread(texThread);
  for (size_t begin = 0; begin < count; begin += kChunk) {
    const size_t n = std::min(kChunk, count - begin);
    for (size_t j = 0; j < n; ++j) ok[j] = mapPoint(hits[begin + j], at[j]);
    for (int slot = 0; slot < kSlots; ++slot)
      for (size_t j = 0; j < n; ++j) {
        const int id = ok[j] ? slotTexture(mm, *params[begin + j], slot) : -1;
        if (id >= 0) results[slot][j] = lookUp(set->textures, thread, slot, id, at[j].tc);
      }
    for (size_t j = 0; j < n; ++j) {
      if (!ok[j]) continue;
      const MapLookup* look[kSlots];
      for (int slot = 0; slot < kSlots; ++slot) look[slot] = &results[slot][j];
      applyLookups(mm, at[j], hits[begin + j].ng, look, *params[begin + j], *ns[begin + j]);
    }
  }
}

Vec3f reflectionRadiance(const TextureSet* set, TextureThread* texThread, const ReflectionMap& r,
                         const Vec3f& dir, bool* covered) {
  const Textures& textures = set->textures;
  Textures::Perthread* thread = perthread(texThread);
  // The projection gives the image coordinates; the map's options (-o -s -t -clamp -mm
  // -blendu -blendv -boost) apply to them as to any map's uv (spec §2.7, §2.10).
  TexColor c;
  if (r.sphere >= 0) {
    Vec2f st = mtl::latLongUv(dir);
    mtl::BlurST blur = mtl::latLongBlur(r.sharpness);
    c = textures.lookupReflection(thread, r.sphere, st.x, st.y, dir, true, blur.s, blur.t);
  } else {
    mtl::CubeLookup cl = mtl::cubeLookup(dir);
    int id = r.cube[size_t(cl.face)];
    if (id < 0) return Vec3f(0.0f);  // a missing face reflects black
    mtl::BlurST blur = mtl::cubeFaceBlur(r.sharpness);
    c = textures.lookupReflection(thread, id, cl.uv.x, cl.uv.y, dir, false, blur.s, blur.t);
  }
  // Not applied: -clamp on and a uv' outside [0,1] (or a failed lookup): the map does not cover
  // this direction, the caller shows what the ray would see without it.
  if (!c.applied && covered) *covered = false;
  return c.applied ? c.rgb : Vec3f(0.0f);
}

TriangleMesh displace(const TextureSet* set, const TriangleMesh& mesh,
                      const std::vector<MaterialMaps>& maps, Diagnostics& diagnostics) {
  const Textures& tex = set->textures;
  std::vector<MaterialDisplacement> per(maps.size());
  for (size_t i = 0; i < maps.size(); ++i) {
    if (maps[i].disp < 0) continue;
    per[i].enabled = true;
    per[i].scale = 1.0f;
    per[i].rate = tex.info(maps[i].disp).options.scale.z;
  }
  auto height = [&](uint32_t material, const Vec3f& uvw, const Vec3f& P, const Vec3f&) {
    TexCoord tc;
    tc.uvw = uvw;
    tc.objectP = P;
    TexScalar s = tex.lookupScalar(tex.threadInfo(), maps[material].disp, tc);
    return s.applied ? s.value : 0.0f;  // outside a -clamp region: not displaced
  };
  return displaceMesh(mesh, per, height, diagnostics);
}

std::string readImage(const std::filesystem::path& path, ImageRGBA& image, ImageFileInfo* info) {
  // (Damage first, the data too: libpng would print its own errors to stderr while
  // OpenImageIO reads it.)
  if (std::string damage = imageFileDamage(path, /*decoding=*/true); !damage.empty())
    return fmt::format("{}: {}", path.string(), damage);
  auto in = OIIO::ImageInput::open(path.string());
  if (!in)
    return fmt::format("{}: cannot read image: {}", path.string(), oneLine(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      int64_t(spec.width) * spec.height > (int64_t(1) << 28))
    return fmt::format("{}: unusable image size {}x{}", path.string(), spec.width, spec.height);
  const int w = spec.width, h = spec.height, nc = spec.nchannels;
  std::vector<float> pixels;
  try {
    pixels.resize(size_t(w) * size_t(h) * size_t(nc));
  } catch (const std::bad_alloc&) {
    return fmt::format("{}: image too large", path.string());
  }
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, pixels.data()) || in->has_error())
    return fmt::format("{}: cannot read image: {}", path.string(), oneLine(in->geterror()));
  // RGB = the first three channels (grey: the first), alpha = the spec's alpha channel, or the
  // second of a two-channel (grey + alpha) image.
  const int alpha = spec.alpha_channel >= 0 ? spec.alpha_channel : nc == 2 ? 1 : -1;
  ImageRGBA result(w, h);
  for (size_t i = 0, n = size_t(w) * size_t(h); i < n; ++i) {
    const float* p = &pixels[i * size_t(nc)];
    float* q = &result.pixels[i * 4];
    for (int c = 0; c < 3; ++c) q[c] = p[nc >= 3 ? c : 0];
    q[3] = alpha >= 0 ? p[alpha] : 1.0f;
  }
  image = std::move(result);
  if (info) {
    info->channels = nc;
    info->floatPixels = spec.format.is_floating_point();
  }
  return {};
}

std::string writePreviewFile(const std::filesystem::path& path, const ImageRGBA& image,
                             const PreviewRequest& request) {
  return writePreview(path, image, previewOptions(request));
}

const ImagingApi kApi = {
    kImagingAbiVersion, imagingFingerprint(), createTextureSet,
    destroyTextureSet,  prepareTextures,      addTexture,
    textureInfo,        textureConversions,   textureReuses,
    createThread,       destroyThread,        applyMaps,
    applyMapsBatch,     reflectionRadiance,   displace,
    readImage,          writePreviewFile,     startLiveServer,
    liveServerPort,     stopLiveServer,       useTemporaryFileRegistry,
};

}  // namespace
}  // namespace illum

// The module's one export: the table, if the caller was built with the same ABI and layouts.
extern "C" __attribute__((visibility("default"))) const illum::ImagingApi* illum_imaging_module(
    uint32_t abiVersion, uint64_t fingerprint) {
  if (abiVersion != illum::kImagingAbiVersion || fingerprint != illum::imagingFingerprint())
    return nullptr;
  return &illum::kApi;
}
