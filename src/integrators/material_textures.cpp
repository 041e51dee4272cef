#include "integrators/material_textures.h"

#include <fmt/format.h>

#include "mtl/bump_mapping.h"
#include "mtl/reflection_map.h"
#include "mtl/texture_mapping.h"
#include "texture/displacement.h"

namespace illum {

namespace {

// Solves dPdu du + dPdv dv = d in the least-squares sense (the uv change of a surface step).
Vec2f uvStep(const Vec3f& dPdu, const Vec3f& dPdv, const Vec3f& d) {
  float a = dot(dPdu, dPdu), b = dot(dPdu, dPdv), c = dot(dPdv, dPdv);
  float det = a * c - b * b;
  if (!(std::fabs(det) > 1e-30f)) return {0, 0};
  float r0 = dot(dPdu, d), r1 = dot(dPdv, d);
  return {(c * r0 - b * r1) / det, (a * r1 - b * r0) / det};
}

}  // namespace

SceneTextures::SceneTextures() : textures_(std::make_unique<Textures>()) {}
SceneTextures::~SceneTextures() = default;

void SceneTextures::load(const Model& model, Diagnostics& diagnostics) {
  maps_.assign(model.materials.size(), {});
  reflectionOf_.assign(model.materials.size(), -1);
  for (size_t i = 0; i < model.materials.size(); ++i) {
    const MtlMaterial& m = model.materials[i];
    const std::string lib = libraryPathOf(model, m);
    TextureAddOptions opt;
    opt.mtlFile = lib;
    opt.highQuality = m.mapAat;
    auto add = [&](const std::optional<TextureMap>& map, TextureRole role) {
      if (!map || map->resolvedPath.empty()) return -1;
      return textures_->add(*map, role, diagnostics, opt);
    };
    MaterialMaps& mm = maps_[i];
    mm.ka = add(m.map_Ka, TextureRole::Color);
    mm.kd = add(m.map_Kd, TextureRole::Color);
    mm.ks = add(m.map_Ks, TextureRole::Color);
    mm.ke = add(m.map_Ke, TextureRole::Color);
    mm.ns = add(m.map_Ns, TextureRole::Scalar);
    mm.d = add(m.map_d, TextureRole::Scalar);
    mm.decal = add(m.decal, TextureRole::Decal);
    mm.bump = add(m.bump, TextureRole::Bump);
    mm.norm = add(m.norm, TextureRole::Normal);
    mm.disp = add(m.disp, TextureRole::Scalar);
    if (m.norm) mm.normalStrength = m.norm->options.bumpMultiplier;
    mm.any = mm.ka >= 0 || mm.kd >= 0 || mm.ks >= 0 || mm.ke >= 0 || mm.ns >= 0 || mm.d >= 0 ||
             mm.decal >= 0 || mm.bump >= 0 || mm.norm >= 0;
    anyMaps_ |= mm.any;
    anyDisplacement_ |= mm.disp >= 0;

    ReflectionMap r;
    r.sharpness = m.sharpness.value_or(60.0f);
    r.sphere = add(m.reflSphere, TextureRole::Reflection);
    bool cube = false;
    for (size_t f = 0; f < 6; ++f) {
      r.cube[f] = add(m.reflCube[f], TextureRole::Reflection);
      cube |= r.cube[f] >= 0;
    }
    if (r.sphere >= 0 || cube) {
      if (cube && r.sphere < 0) {
        for (size_t f = 0; f < 6; ++f)
          if (r.cube[f] < 0)
            diagnostics.warn(lib, int(m.loc.line), 0,
                             fmt::format("material '{}': refl cube face {} missing; that face "
                                         "reflects black",
                                         m.name, f),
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
                                   m.name),
                       "maps-without-vt");
    }
  }
}

Vec3f SceneTextures::reflectionRadiance(Textures::Perthread* thread, int index,
                                        const Vec3f& dir) const {
  const ReflectionMap& r = reflections_[size_t(index)];
  if (r.sphere >= 0) {
    Vec2f st = mtl::latLongUv(dir);
    mtl::BlurST blur = mtl::latLongBlur(r.sharpness);
    TexColor c = textures_->lookupImage(thread, r.sphere, st.x, st.y, 0, 0, 0, 0, blur.s, blur.t);
    return c.applied ? c.rgb : Vec3f(0.0f);
  }
  mtl::CubeLookup cl = mtl::cubeLookup(dir);
  int id = r.cube[size_t(cl.face)];
  if (id < 0) return Vec3f(0.0f);
  mtl::BlurST blur = mtl::cubeFaceBlur(r.sharpness);
  TexColor c = textures_->lookupImage(thread, id, cl.uv.x, cl.uv.y, 0, 0, 0, 0, blur.s, blur.t);
  return c.applied ? c.rgb : Vec3f(0.0f);
}

TriangleMesh SceneTextures::displace(const TriangleMesh& mesh, Diagnostics& diagnostics) const {
  std::vector<MaterialDisplacement> per(maps_.size());
  for (size_t i = 0; i < maps_.size(); ++i) {
    if (maps_[i].disp < 0) continue;
    per[i].enabled = true;
    per[i].scale = 1.0f;
    per[i].rate = textures_->info(maps_[i].disp).options.scale.z;
  }
  const Textures& tex = *textures_;
  auto height = [&](uint32_t material, const Vec3f& uvw, const Vec3f& P, const Vec3f&) {
    TexCoord tc;
    tc.uvw = uvw;
    tc.objectP = P;
    TexScalar s = tex.lookupScalar(tex.threadInfo(), maps_[material].disp, tc);
    return s.applied ? s.value : 0.0f;  // outside a -clamp region: not displaced
  };
  return displaceMesh(mesh, per, height, diagnostics);
}

void applyMaterialMaps(const SceneTextures& st, Textures::Perthread* thread,
                       const TriangleMesh& mesh, uint32_t tri, float b1, float b2, const Vec3f& p,
                       const Vec3f& rayDir, float footprintWidth, const CameraRay* differentials,
                       MaterialParams& m, Vec3f& ns, const Vec3f& ng) {
  const MaterialMaps& mm = st.maps(mesh.materialIds[tri]);
  if (!mm.any) return;
  const int32_t t0 = mesh.texcoordIndices[3 * tri], t1 = mesh.texcoordIndices[3 * tri + 1],
                t2 = mesh.texcoordIndices[3 * tri + 2];
  if (t0 < 0 || t1 < 0 || t2 < 0) return;  // no vt: maps skipped (spec §1.5)
  const Textures& tex = st.textures();
  const float b0 = 1 - b1 - b2;
  const Vec3f &uv0 = mesh.texcoords[size_t(t0)], &uv1 = mesh.texcoords[size_t(t1)],
              &uv2 = mesh.texcoords[size_t(t2)];
  const Vec3f &p0 = mesh.positions[mesh.indices[3 * tri]],
              &p1 = mesh.positions[mesh.indices[3 * tri + 1]],
              &p2 = mesh.positions[mesh.indices[3 * tri + 2]];
  const mtl::TangentFrame frame =
      mtl::triangleTangentFrame(p0, p1, p2, {uv0.x, uv0.y}, {uv1.x, uv1.y}, {uv2.x, uv2.y});

  TexCoord tc;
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

  // Colour maps multiply K; under a decal they blend: K = map·δ + K·(1 - δ) (spec §2.8).
  float delta = 0;
  if (mm.decal >= 0) {
    TexScalar s = tex.lookupScalar(thread, mm.decal, tc);
    delta = s.applied ? clamp01(s.value) : 0.0f;
  }
  auto colorMap = [&](int id, Vec3f& K) {
    if (id < 0) return;
    TexColor c = tex.lookup(thread, id, tc);
    if (!c.applied) return;  // -clamp on, outside [0,1]: the base material shows through
    K = mm.decal >= 0 ? mtl::decalBlend(c.rgb, K, delta) : K * c.rgb;
  };
  colorMap(mm.kd, m.kd);
  colorMap(mm.ks, m.ks);
  if (mm.ke >= 0) {
    TexColor c = tex.lookup(thread, mm.ke, tc);
    if (c.applied) m.ke = m.ke * c.rgb;
  }
  if (mm.ns >= 0) {
    TexScalar s = tex.lookupScalar(thread, mm.ns, tc);
    if (s.applied) {
      m.ns = std::max(0.0f, m.ns * s.value);
      m.alpha = alphaFromNs(m.ns);
    }
  }
  if (mm.d >= 0) {
    TexScalar s = tex.lookupScalar(thread, mm.d, tc);
    if (s.applied) m.d = clamp01(m.d * s.value);
  }
  if (mm.bump >= 0) {
    TexScalar h = tex.lookupHeight(thread, mm.bump, tc);
    if (h.applied) {
      // Shading derivatives: the triangle's dP/du, dP/dv projected onto the plane of the
      // interpolated normal, so that the bumped normal stays smooth across triangles (their
      // cross product would otherwise be the facet normal).
      Vec3f dPdu = frame.dPdu - ns * dot(ns, frame.dPdu);
      Vec3f dPdv = frame.dPdv - ns * dot(ns, frame.dPdv);
      ns = mtl::clampToHemisphere(mtl::bumpedNormal(ns, dPdu, dPdv, h.ddu, h.ddv), ng);
    }
  }
  if (mm.norm >= 0) {
    TexColor c = tex.lookup(thread, mm.norm, tc);
    if (c.applied) {
      Vec3f n = mtl::normalMapStrength(mtl::decodeNormalTexel(c.rgb), mm.normalStrength);
      ns = mtl::clampToHemisphere(mtl::applyNormalMap(ns, frame.dPdu, frame.dPdv, n), ng);
    }
  }
}

}  // namespace illum
