#include "integrators/material_textures.h"

#include <fmt/format.h>

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <utility>

#include "imaging/imaging.h"
#include "scene/text_lexer.h"

namespace illum {
namespace {
// MtlMaterial::reflCube's order, as the statements name the faces (spec §2.10).
const char* const kCubeFaces[6] = {"cube_top",  "cube_bottom", "cube_front",
                                   "cube_back", "cube_left",   "cube_right"};

// The maps load() registers and the roles it gives them, guessed before it runs, so that their
// images can be converted together (a guess that misses only leaves that image to be converted
// alone when load() adds it). Under `blender`, -cc is not read (load()'s asRead), so the maps
// it would change are copied into `adjusted` without it.
std::vector<std::pair<const TextureMap*, TextureRole>> mapsToConvert(
    const Model& model, Policy policy, std::deque<TextureMap>& adjusted) {
  const bool blender = policy == Policy::Blender;
  std::vector<std::pair<const TextureMap*, TextureRole>> out;
  auto want = [&](const std::optional<TextureMap>& map, TextureRole role) {
    if (!map || map->resolvedPath.empty()) return;
    const TextureMap* m = &*map;
    if (blender && m->options.colorCorrection) {
      adjusted.push_back(*m);
      adjusted.back().options.colorCorrection = false;
      m = &adjusted.back();
    }
    out.emplace_back(m, role);
  };
  const auto bumped = [](const std::optional<TextureMap>& t) {
    return t && t->options.bumpMultiplier != 0;
  };
  for (const MtlMaterial& m : model.materials) {
    for (const auto* map : {&m.map_Ka, &m.map_Kd, &m.map_Ks, &m.map_Ke})
      want(*map, TextureRole::Color);
    want(m.map_Ns, TextureRole::Scalar);
    want(m.map_d, TextureRole::Scalar);
    want(m.disp, TextureRole::Scalar);
    if (blender) {
      want(m.reflSphere, TextureRole::Scalar);
      want(m.bump ? m.bump : m.norm, TextureRole::Normal);
      continue;
    }
    if (!m.map_d) want(m.map_Tr, TextureRole::Scalar);
    want(m.decal, TextureRole::Decal);
    if (bumped(m.bump)) want(m.bump, TextureRole::Bump);
    if (bumped(m.norm)) want(m.norm, TextureRole::Normal);
    if (policy == Policy::Physical) {
      for (const auto* map : {&m.map_Pr, &m.map_Pm, &m.map_Ps}) want(*map, TextureRole::Scalar);
      want(m.map_RMA, TextureRole::Normal);
      want(m.map_ORM, TextureRole::Normal);
    }
    want(m.reflSphere, TextureRole::Reflection);
    for (const auto& face : m.reflCube) want(face, TextureRole::Reflection);
  }
  return out;
}
}  // namespace

size_t TextureList::cacheConversions() const { return api_ ? api_->textureConversions(set_) : 0; }
size_t TextureList::cacheReuses() const { return api_ ? api_->textureReuses(set_) : 0; }

SceneTextures::SceneTextures() = default;
SceneTextures::~SceneTextures() {
  if (api_) api_->destroyTextureSet(set_);
}

void SceneTextures::load(const Model& model, Diagnostics& diagnostics, Policy policy,
                         const TextureSetOptions& options) {
  const bool blender = policy == Policy::Blender;
  maps_.assign(model.materials.size(), {});
  registered_.assign(model.materials.size(), {});
  reflectionOf_.assign(model.materials.size(), -1);
  auto loadModule = [&] {  // at the first map: now the imaging module is needed
    if (api_) return;
    api_ = &imagingModule();
    set_ = api_->createTextureSet(options);
    list_.api_ = api_;
    list_.set_ = set_;
  };
  // A scene's images converted several at once first (on a first render; a cached one is
  // found at once), then registered one by one below.
  {
    std::deque<TextureMap> adjusted;
    const auto wanted = mapsToConvert(model, policy, adjusted);
    if (wanted.size() > 1) {
      loadModule();
      api_->prepareTextures(set_, wanted);
    }
  }
  for (size_t i = 0; i < model.materials.size(); ++i) {
    const MtlMaterial& m = model.materials[i];
    const std::string lib = libraryPathOf(model, m);
    TextureAddOptions opt;
    opt.mtlFile = lib;
    opt.highQuality = m.mapAat;
    auto add = [&](const std::optional<TextureMap>& map, TextureRole role) {
      if (!map || map->resolvedPath.empty()) return -1;
      loadModule();
      const int id = api_->addTexture(set_, *map, role, diagnostics, opt);
      if (id >= 0) {
        if (size_t(id) != list_.infos_.size()) throw std::logic_error("texture ids out of order");
        list_.infos_.push_back(api_->textureInfo(set_, id));
        registered_[i].emplace_back(map->keyword, id);
      }
      return id;
    };
    MaterialMaps& mm = maps_[i];
    // Blender 3.4's importer reads only -o, -s, -bm and -type (obj-mtl-spec.md §4.6): the
    // other options (-clamp, -mm, -t, -imfchan, -blendu, ...) are dropped under `blender`.
    // (-colorspace is illum's own and is kept.)
    const auto asRead = [&](const std::optional<TextureMap>& map) {
      if (!blender || !map) return map;
      std::optional<TextureMap> kept = map;
      TextureOptions o;
      o.offset = map->options.offset;
      o.scale = map->options.scale;
      o.bumpMultiplier = map->options.bumpMultiplier;
      o.type = map->options.type;
      o.colorspace = map->options.colorspace;
      for (const std::string& given : map->options.given) {
        const std::string name = lex::toLower(given);
        if (name == "-o" || name == "-s" || name == "-bm" || name == "-type" ||
            name == "-colorspace")
          o.given.push_back(given);
      }
      kept->options = std::move(o);
      return kept;
    };
    mm.ka = add(asRead(m.map_Ka), TextureRole::Color);
    mm.kd = add(asRead(m.map_Kd), TextureRole::Color);
    mm.ks = add(asRead(m.map_Ks), TextureRole::Color);
    mm.ke = add(asRead(m.map_Ke), TextureRole::Color);
    if (blender) {
      // Blender 3.4's importer: map_Ns drives Roughness, refl Metallic, map_d Alpha from the
      // image's alpha output (1 for an image without alpha: no cut-out), bump is a normal map
      // of strength max(0, -bm), where an absent -bm is -1, so strength 0.
      mm.pr = add(asRead(m.map_Ns), TextureRole::Scalar);
      mm.pm = add(asRead(m.reflSphere), TextureRole::Scalar);
      std::optional<TextureMap> alpha = asRead(m.map_d);
      if (alpha) alpha->options.imfchan = mtl::kAlphaOrOne;
      mm.d = add(alpha, TextureRole::Scalar);
      const std::optional<TextureMap> normal = asRead(m.bump ? m.bump : m.norm);
      mm.norm = add(normal, TextureRole::Normal);
      const auto bmWritten = [](const TextureMap& t) {
        return std::any_of(t.options.given.begin(), t.options.given.end(),
                           [](const std::string& g) { return lex::toLower(g) == "-bm"; });
      };
      if (m.bump)
        mm.normalStrength =
            bmWritten(*normal) ? std::max(0.0f, normal->options.bumpMultiplier) : 0.0f;
      else if (m.norm)
        mm.normalStrength = normal->options.bumpMultiplier;
    } else {
      mm.ns = add(m.map_Ns, TextureRole::Scalar);
      // map_d naming map_Kd's own file, without -imfchan: the image's alpha where it has one
      // (obj-mtl-spec.md §5 item 39: a leaf or fence texture's cut-out is its alpha, and its
      // luminance made the whole surface partly transparent), else its luminance, as for any
      // map_d. An -imfchan written in the file wins.
      std::optional<TextureMap> coverage = m.map_d;
      if (coverage && !coverage->options.imfchan && m.map_Kd && !coverage->resolvedPath.empty() &&
          coverage->resolvedPath == m.map_Kd->resolvedPath)
        coverage->options.imfchan = mtl::kAlphaIfPresent;
      mm.d = add(coverage, TextureRole::Scalar);
      // map_Tr is read as Tr is, inverted (spec §4.8): d × (1 − value), only without map_d
      // (which wins, as d wins over Tr; interpretMtl notes it).
      if (!m.map_d && m.map_Tr) {
        mm.d = add(m.map_Tr, TextureRole::Scalar);
        mm.dFromTr = mm.d >= 0;
      }
      mm.decal = add(m.decal, TextureRole::Decal);
      // -bm 0 is exactly no bump (README, Textures): the map is not used at all, so the
      // material keeps the path (and the bits) it has without it.
      const auto strength = [](const std::optional<TextureMap>& t) {
        return t ? t->options.bumpMultiplier : 0.0f;
      };
      mm.bump = strength(m.bump) != 0 ? add(m.bump, TextureRole::Bump) : -1;
      mm.norm = strength(m.norm) != 0 ? add(m.norm, TextureRole::Normal) : -1;
      if (mm.norm >= 0) mm.normalStrength = m.norm->options.bumpMultiplier;
      if (policy == Policy::Physical) {
        mm.pr = add(m.map_Pr, TextureRole::Scalar);
        mm.pm = add(m.map_Pm, TextureRole::Scalar);
        mm.ps = add(m.map_Ps, TextureRole::Scalar);
        // Packed maps are data in RGB: the normal-map role reads raw RGB.
        mm.rma = add(m.map_RMA, TextureRole::Normal);
        mm.orm = add(m.map_ORM, TextureRole::Normal);
      }
    }
    mm.disp = add(m.disp, TextureRole::Scalar);
    mm.any = mm.ka >= 0 || mm.kd >= 0 || mm.ks >= 0 || mm.ke >= 0 || mm.ns >= 0 || mm.d >= 0 ||
             mm.decal >= 0 || mm.bump >= 0 || mm.norm >= 0 || mm.pr >= 0 || mm.pm >= 0 ||
             mm.ps >= 0 || mm.rma >= 0 || mm.orm >= 0;
    anyMaps_ |= mm.any;
    anyDisplacement_ |= mm.disp >= 0;

    ReflectionMap r;
    r.sharpness = std::clamp(m.sharpness.value_or(60.0f), 0.0f, 1000.0f);  // §2.5, as warned
    // refl takes every option spec §2.7 lists for it (applied to the projection's uv), but
    // -bm (bump only) and -imfchan (a scalar map's channel) mean nothing for an RGB
    // environment: said once, at the statement.
    auto unusedReflOptions = [&](const std::optional<TextureMap>& map) {
      if (!map || blender) return;
      bool said[2] = {false, false};  // -bm, -imfchan (each once, even if written twice)
      for (const std::string& given : map->options.given) {
        const std::string o = lex::toLower(given);
        if ((o != "-bm" && o != "-imfchan") || std::exchange(said[o == "-bm" ? 0 : 1], true))
          continue;
        diagnostics.warn(lib, int(map->loc.line), 0,
                         fmt::format("{}: option {} has no meaning for a reflection map; ignored",
                                     map->keyword, o),
                         "refl-option");
      }
    };
    unusedReflOptions(m.reflSphere);
    for (const auto& face : m.reflCube) unusedReflOptions(face);
    // (Under `blender` the sphere map is the metallic texture, and Blender has no cube maps.)
    r.sphere = blender ? -1 : add(m.reflSphere, TextureRole::Reflection);
    bool cube = false;
    for (size_t f = 0; f < 6 && !blender; ++f) {
      r.cube[f] = add(m.reflCube[f], TextureRole::Reflection);
      cube |= r.cube[f] >= 0;
    }
    if (r.sphere >= 0 || cube) {
      // §2.10: a sphere or a set of six, not both; the sphere is the one the shading reads.
      if (cube && r.sphere >= 0)
        diagnostics.warn(lib, int(m.reflSphere->loc.line), 0,
                         fmt::format("material '{}' has both 'refl -type sphere' and cube faces "
                                     "(§2.10: one sphere or one set of six): the sphere is used, "
                                     "the cube faces are ignored",
                                     excerpt(m.name)),
                         "refl-cube");
      if (cube && r.sphere < 0) {
        for (size_t f = 0; f < 6; ++f)
          if (r.cube[f] < 0)
            diagnostics.warn(lib, int(m.loc.line), 0,
                             fmt::format("material '{}': no 'refl -type {}'; that face "
                                         "reflects black",
                                         excerpt(m.name), kCubeFaces[f]),
                             "refl-cube");
      }
      reflectionOf_[i] = int(reflections_.size());
      reflections_.push_back(r);
    }
  }

  // Faces without vt whose material has maps: the spec renders them without the maps.
  std::vector<bool> warned(model.materials.size(), false);
  for (size_t t = 0; t < model.mesh.triangleCount(); ++t) {
    uint32_t mat = model.mesh.materialIds[t];
    if (!maps_[mat].any && maps_[mat].disp < 0) continue;
    if (model.mesh.texcoordIndices[3 * t] >= 0) continue;
    if (!warned[mat]) {
      warned[mat] = true;
      const MtlMaterial& m = model.materials[mat];
      diagnostics.warn(libraryPathOf(model, m), int(m.loc.line), 0,
                       fmt::format("material '{}' has texture maps but some of its faces have no "
                                   "texture coordinates (vt): the maps are skipped there",
                                   excerpt(m.name)),
                       "maps-without-vt");
    }
  }
}

void SceneTextures::ThreadDeleter::operator()(TextureThread* t) const {
  if (t && owner->api_) owner->api_->destroyThread(owner->set_, t);
}

SceneTextures::OwnedThread SceneTextures::newThread() const {
  return OwnedThread(api_ ? api_->createThread(set_) : nullptr, ThreadDeleter{this});
}

TriangleMesh SceneTextures::displace(const TriangleMesh& mesh, Diagnostics& diagnostics) const {
  if (!api_ || !anyDisplacement_) return mesh;
  return api_->displace(set_, mesh, maps_, diagnostics);
}

void applyMaterialMaps(const SceneTextures& st, TextureThread* thread, const TriangleMesh& mesh,
                       uint32_t tri, float b1, float b2, const Vec3f& p, const Vec3f& rayDir,
                       float footprintWidth, const CameraRay* differentials, MaterialParams& m,
                       Vec3f& ns, const Vec3f& ng) {
  const MaterialMaps& mm = st.maps(mesh.materialIds[tri]);
  if (!mm.any) return;
  if (mesh.texcoordIndices[3 * tri] < 0 || mesh.texcoordIndices[3 * tri + 1] < 0 ||
      mesh.texcoordIndices[3 * tri + 2] < 0)
    return;  // no vt: maps skipped (spec §1.5)
  MapHit hit;
  hit.mesh = &mesh;
  hit.tri = tri;
  hit.b1 = b1;
  hit.b2 = b2;
  hit.p = p;
  hit.rayDir = rayDir;
  hit.ng = ng;
  hit.footprintWidth = footprintWidth;
  hit.differentials = differentials;
  st.api()->applyMaps(st.set(), thread, mm, hit, m, ns);
}

void applyMaterialMapsBatch(const SceneTextures& st, TextureThread* thread, uint32_t material,
                            const MapHit* hits, size_t count, MaterialParams* const* params,
                            Vec3f* const* ns) {
  const MaterialMaps& mm = st.maps(material);
  if (!mm.any || count == 0) return;
  st.api()->applyMapsBatch(st.set(), thread, mm, hits, count, params, ns);
}

}  // namespace illum
