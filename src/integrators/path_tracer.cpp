#include "integrators/path_tracer.h"

#include "core/warp.h"
#include "integrators/classic.h"
#include "integrators/diffuse_kernel.h"
#include "integrators/matte_kernel.h"
#include "mtl/bump_mapping.h"

namespace illum {

namespace {

// Russian roulette starts after this many segments (DESIGN.md §6).
constexpr int kRouletteStart = 4;
// Bound on surfaces a path (or shadow ray) may pass straight through, so that stacks of
// dissolved sheets cannot loop forever.
constexpr int kMaxPassThroughs = 256;
// Meshes above this many triangles (1.5 MB of indices) get their hit triangles prefetched.
constexpr size_t kPrefetchTriangles = 1 << 17;

}  // namespace

namespace {

// A hit's point. Interpolating the vertices is more precise than origin + t * direction.
Vec3f hitPosition(const TriangleMesh& mesh, const RayHit& hit) {
  const uint32_t* index = &mesh.indices[3 * size_t(hit.primitive)];
  const float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  return mesh.positions[index[0]] * b0 + mesh.positions[index[1]] * b1 +
         mesh.positions[index[2]] * b2;
}
// The point and the unit geometric normal (as the triangle winds).
struct HitPoint {
  Vec3f p, ng;
};
HitPoint hitPoint(const TriangleMesh& mesh, const RayHit& hit) {
  const uint32_t* index = &mesh.indices[3 * size_t(hit.primitive)];
  const Vec3f &p0 = mesh.positions[index[0]], &p1 = mesh.positions[index[1]],
              &p2 = mesh.positions[index[2]];
  return {hitPosition(mesh, hit), normalize(cross(p1 - p0, p2 - p0))};
}

}  // namespace

SurfaceInteraction surfaceAt(const TriangleMesh& mesh, const RayHit& hit, const Vec3f& wo) {
  SurfaceInteraction s;
  const uint32_t t = hit.primitive;
  s.primitive = t;
  s.b1 = hit.u;
  s.b2 = hit.v;
  s.wo = wo;
  const uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1],
                 i2 = mesh.indices[3 * t + 2];
  const float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  const HitPoint h = hitPoint(mesh, hit);
  s.p = h.p;
  s.ng = h.ng;
  s.ns = s.ng;
  const int32_t n0 = mesh.normalIndices[3 * t], n1 = mesh.normalIndices[3 * t + 1],
                n2 = mesh.normalIndices[3 * t + 2];
  bool interpolated = false;
  if (n0 >= 0 && n1 >= 0 && n2 >= 0) {
    Vec3f n = normalize(mesh.normals[size_t(n0)] * b0 + mesh.normals[size_t(n1)] * b1 +
                        mesh.normals[size_t(n2)] * b2);
    if (lengthSquared(n) > 0) s.ns = n, interpolated = true;
  }
  if (!mesh.vertexColors.empty())
    s.kdScale =
        mesh.vertexColors[i0] * b0 + mesh.vertexColors[i1] * b1 + mesh.vertexColors[i2] * b2;
  s.material = mesh.materialIds[t];
  s.front = dot(s.ng, wo) > 0;
  if (!s.front) {
    s.ng = -s.ng;
    s.ns = -s.ns;
  }
  // A shading normal on the far side of the surface would make the BSDF see light from below.
  if (dot(s.ns, s.ng) <= 0) s.ns = s.ng;
  // (Flat faces keep their own normal: the viewer is always above its horizon.)
  if (interpolated) s.ns = validShadingNormal(s.ng, wo, s.ns);
  return s;
}

const MaterialParams& materialAt(const RenderScene& scene, TextureThread* texThread,
                                 SurfaceInteraction& si, const Vec3f& rayDir, float footprint,
                                 const CameraRay* cameraRay, MaterialParams& mapped) {
  const MaterialParams& own = scene.materials[si.material];
  if (!scene.textures || !scene.textures->maps(si.material).any) return own;
  mapped = own;
  applyMaterialMaps(*scene.textures, texThread, *scene.mesh, si.primitive, si.b1, si.b2, si.p,
                    rayDir, footprint, cameraRay, mapped, si.ns, si.ng);
  return mapped;
}

// (Tangents from the uv derivatives, obj-mtl-spec.md §4.4; without vt an arbitrary tangent.)
Vec3f tangentAt(const TriangleMesh& mesh, const SurfaceInteraction& s) {
  const uint32_t t = s.primitive;
  const Vec3f &p0 = mesh.positions[mesh.indices[3 * t]],
              &p1 = mesh.positions[mesh.indices[3 * t + 1]],
              &p2 = mesh.positions[mesh.indices[3 * t + 2]];
  if (mesh.texcoordIndices.size() <= 3 * size_t(t) + 2 || mesh.texcoordIndices[3 * t] < 0 ||
      mesh.texcoordIndices[3 * t + 1] < 0 || mesh.texcoordIndices[3 * t + 2] < 0)
    return Frame(s.ns).s;
  const Vec3f& uv0 = mesh.texcoords[size_t(mesh.texcoordIndices[3 * t])];
  const Vec3f& uv1 = mesh.texcoords[size_t(mesh.texcoordIndices[3 * t + 1])];
  const Vec3f& uv2 = mesh.texcoords[size_t(mesh.texcoordIndices[3 * t + 2])];
  return mtl::triangleTangentFrame(p0, p1, p2, {uv0.x, uv0.y}, {uv1.x, uv1.y}, {uv2.x, uv2.y}).dPdu;
}

namespace {

bool isLightGeometry(const RenderScene& scene, uint32_t geometry) {
  return geometry == scene.quadLightGeometry || geometry == scene.sphereLightGeometry;
}

// The shadow ray towards a light sample: from just off the surface on the light's side to just
// off area lights (so it never hits the light it aims at). tMax INFINITY: to the environment.
struct ShadowRay {
  Vec3f origin, dir;
  float tMax = 0;
  bool empty = false;  // the light point coincides with the origin: nothing can block it
};

ShadowRay shadowRayTo(const Vec3f& p, const Vec3f& ng, const LightSample& ls) {
  ShadowRay r;
  r.origin = offsetRayOrigin(p, dot(ls.wi, ng) > 0 ? ng : -ng);
  if (!std::isfinite(ls.distance)) {
    r.dir = ls.wi;
    r.tMax = INFINITY;
    return r;
  }
  Vec3f target = ls.lightPoint;
  if (!isBlack(ls.lightNormal))
    target = offsetRayOrigin(ls.lightPoint,
                             dot(ls.lightNormal, ls.wi) < 0 ? ls.lightNormal : -ls.lightNormal);
  Vec3f d = target - r.origin;
  float dist = length(d);
  if (!(dist > 0)) {
    r.empty = true;
    return r;
  }
  r.dir = d / dist;
  r.tMax = dist * (1 - 1e-4f);
  return r;
}

// Queues path i's occlusion test, which adds `carried` when the ray is unblocked.
void queueShadowRay(PathBatch& b, uint32_t i, const ShadowRay& r, const Vec3f& carried) {
  b.sox[i] = r.origin.x, b.soy[i] = r.origin.y, b.soz[i] = r.origin.z;
  b.sdx[i] = r.dir.x, b.sdy[i] = r.dir.y, b.sdz[i] = r.dir.z;
  b.sMax[i] = r.tMax;
  b.shR[i] = carried.x, b.shG[i] = carried.y, b.shB[i] = carried.z;
  b.shadowIds.push_back(i);
}

}  // namespace

float lightSampleTransmittance(const RenderScene& scene, TextureThread* texThread, const Vec3f& p,
                               const Vec3f& ng, const LightSample& ls) {
  ShadowRay r = shadowRayTo(p, ng, ls);
  if (r.empty) return 1;
  return shadowTransmittance(scene, texThread, r.origin, r.dir, r.tMax);
}

bool mapLightSample(const RenderScene& scene, TextureThread* texThread, LightSample& ls) {
  if (ls.meshTriangle < 0) return true;
  const uint32_t triangle = uint32_t(ls.meshTriangle);
  const uint32_t material = scene.mesh->materialIds[triangle];
  if (!emissionVaries(scene, material)) return true;
  // What shadeSegment sees when a ray from the shading point hits the sampled point: the maps
  // applied there (the finest footprint), one-sided emission, coverage chosen with
  // probability d (expected emission Ke d), thin glass scaled by its d.
  RayHit hit;
  hit.status = RayHit::Status::Hit;
  hit.geometry = scene.meshGeometry;
  hit.primitive = triangle;
  hit.u = ls.b1;
  hit.v = ls.b2;
  SurfaceInteraction s = surfaceAt(*scene.mesh, hit, -ls.wi);
  if (!s.front) return false;
  MaterialParams mapped;
  const MaterialParams& m = materialAt(scene, texThread, s, ls.wi, 0.0f, nullptr, mapped);
  const float coverage = m.thinGlass       ? m.d
                         : m.hasCoverage() ? clamp01(m.dissolve(dot(s.ns, -ls.wi)))
                                           : 1.0f;
  ls.Li = m.ke * coverage;
  return !isBlack(ls.Li);
}

namespace {

// One light sample for next-event estimation (pbrt-v4's SampleLd): the light sample, the BSDF
// value towards it and its multiple-importance weight against BSDF sampling. Only the lobes
// whose rays could have reached this light share the weight: trace-off lobes never reach
// geometry, refl-mapped lobes never the environment (and do not see it at all: their escaping
// rays see the refl map). False when the sample carries nothing.
struct LdSample {
  LightSample light;
  Vec3f f{0.0f};  // f * |cos| of the lobes that see this light
  float misWeight = 1;
};

bool sampleLd(const RenderScene& scene, TextureThread* texThread, const SurfaceInteraction& si,
              const Bsdf& bsdf, float uLight, const Vec2f& uPosition, LdSample& out,
              const EnvironmentSample* envSample) {
  const LightSet& lights = scene.lights;
  if (lights.empty()) return false;
  LightSample& ls = out.light;
  if (!lights.sample(si.p, uLight, uPosition, ls, envSample) || !(ls.pdf > 0)) return false;
  if (!mapLightSample(scene, texThread, ls)) return false;
  const BsdfEval e = bsdf.evalAll(si.wo, ls.wi);
  out.f = ls.environment ? e.fEnv : e.f;
  if (isBlack(out.f)) return false;
  out.misWeight = ls.delta ? 1.0f : powerHeuristic(ls.pdf, ls.environment ? e.pdfEnv : e.pdfTraced);
  return true;
}

// The environment's radiance Le (of density pdf for light sampling) as an escaping ray sees it:
// MIS-weighted unless the vertex it left was a delta lobe's.
Vec3f environmentSeen(const RenderScene& scene, const Vec3f& Le, float pdf, bool prevDelta,
                      float prevPdfEnv) {
  return prevDelta ? Le
                   : Le * powerHeuristic(prevPdfEnv, scene.lights.environmentSelection() * pdf);
}

// Radiance seen by a ray leaving the scene: the `refl` map of the specular lobe that sent it
// (no MIS: light sampling never covers it), else the environment, MIS-weighted against
// environment light sampling with the pdf of the lobes that see the environment.
Vec3f escaped(const RenderScene& scene, TextureThread* thread, const Vec3f& dir, int reflectionMap,
              bool prevDelta, float prevPdfEnv) {
  const Environment& env = scene.lights.environment();
  if (reflectionMap >= 0) {
    bool covered = true;
    const Vec3f L = scene.textures->reflectionRadiance(thread, reflectionMap, dir, &covered);
    if (covered) return L;
    // `refl -clamp on` does not cover dir: the environment, unweighted (light sampling never
    // covers reflection-mapped lobes, their pdfEnv is 0).
    return env.active() ? env.radiance(dir) : Vec3f(0.0f);
  }
  if (!env.active()) return Vec3f(0.0f);
  if (prevDelta) return env.radiance(dir);
  float pdf = 0;
  const Vec3f L = env.radiance(dir, &pdf);
  return environmentSeen(scene, L, pdf, false, prevPdfEnv);
}

// Whether path i's ray left the scene and sees the environment (no refl map sent it).
bool escapesToEnvironment(const PathBatch& b, uint32_t i) {
  return b.hits[i].status == RayHit::Status::Miss && b.reflectionMap[i] < 0;
}

// --clamp-indirect: a contribution carried by a path of `segments` segments, scaled down to
// `limit` (maximum component) when the light bounced at least twice. limit 0: unchanged.
Vec3f clampIndirect(const Vec3f& c, int segments, float limit) {
  if (limit <= 0 || segments < 3) return c;
  const float m = maxComponent(c);
  return m > limit ? c * (limit / m) : c;
}

// Camera-space distance of p: from the eye (perspective) or the image plane (orthographic).
float cameraDistance(const Camera& camera, const Vec3f& p) {
  return camera.orthographic ? dot(p - camera.origin, camera.forward) : length(p - camera.origin);
}

// The AOVs of the surface where path i's camera ray stopped (PathBatch::kAovSurface).
void recordSurface(const RenderScene& scene, PathBatch& b, uint32_t i, const Vec3f& p,
                   uint32_t triangle, bool meshHit) {
  b.aovPending[i] &= uint8_t(~PathBatch::kAovSurface);
  b.aovHas[i] |= PathBatch::kAovSurface;
  b.aovPosition[i] = p;
  b.aovDepth[i] = cameraDistance(scene.camera, p);
  const TriangleMesh& mesh = *scene.mesh;
  b.aovMaterial[i] = meshHit ? mesh.materialIds[triangle] + 1 : 0;
  b.aovObject[i] = meshHit && triangle < mesh.objectIds.size() ? mesh.objectIds[triangle] : 0;
}

// The shading AOVs of path i's first non-delta hit (PathBatch::kAovShading): the sum of its
// non-delta lobes' weights as albedo (each channel at most 1), and the shading normal.
void recordShading(PathBatch& b, uint32_t i, const Vec3f& albedo, const Vec3f& normal) {
  b.aovPending[i] &= uint8_t(~PathBatch::kAovShading);
  b.aovHas[i] |= PathBatch::kAovShading;
  b.aovAlbedo[i] = min(albedo, Vec3f(1.0f));
  b.aovNormal[i] = normal;
}

Vec3f nonDeltaAlbedo(const Bsdf& bsdf) {
  Vec3f sum(0.0f);
  for (int k = 0; k < bsdf.lobeCount(); ++k)
    if (isSmooth(bsdf.lobes()[k].flags)) sum += bsdf.lobes()[k].weight;
  return sum;
}

}  // namespace

float shadowTransmittance(const RenderScene& scene, TextureThread* texThread, const Vec3f& origin,
                          const Vec3f& dir, float distance) {
  if (!scene.shadowsNeedTransmittance)
    return scene.rays.occluded(origin, dir, distance) ? 0.0f : 1.0f;
  float T = 1;
  Vec3f o = origin;
  float remaining = distance;
  for (int pass = 0; pass < kMaxPassThroughs; ++pass) {
    RayHit hit;
    if (!scene.rays.intersect(o, dir, remaining, hit)) return T;
    if (isLightGeometry(scene, hit.geometry)) return 0;
    SurfaceInteraction s = surfaceAt(*scene.mesh, hit, -dir);
    const MaterialParams& own = scene.materials[s.material];
    if (!own.shadowTransparent()) return 0;
    // map_d: the coverage varies over the surface.
    MaterialParams mapped;
    const MaterialParams& m =
        own.dissolveMapped ? materialAt(scene, texThread, s, dir, 0.0f, nullptr, mapped) : own;
    if (!m.matte) T *= 1 - clamp01(m.dissolve(dot(s.ns, dir)));
    if (T <= 0) return 0;
    Vec3f next = offsetRayOrigin(s.p, -s.ng);
    if (std::isfinite(remaining)) remaining -= length(next - o);
    if (remaining <= 0) return T;
    o = next;
  }
  return 0;  // too many layers: treat as blocked
}

namespace {

// Path i's camera ray again, with its differentials (the paths keep only the ray itself).
CameraRay firstHitDifferentials(const RenderScene& scene, const PathBatch& b, uint32_t i) {
  PathSampler sampler(b.seed[i], b.sample[i]);
  sampler.startCamera();
  const Vec2f jitter = sampler.next2();
  return scene.camera.generate(float(b.px[i]) + jitter.x, float(b.py[i]) + jitter.y);
}

// The surfaces of bucket order[begin, end) (every hit on `material`, which has maps) with the
// maps applied, all in one batch (integrators/mapped_surfaces.h): what shadeSegment would work
// out hit by hit.
void prepareMappedSurfaces(const RenderScene& scene, PathBatch& b, size_t begin, size_t end,
                           uint32_t material, TextureThread* texThread) {
  MappedSurfaces& ms = b.mapped;
  const size_t n = end - begin;
  ms.resize(n);
  const MaterialParams& own = scene.materials[material];
  for (size_t j = 0; j < n; ++j) {
    const uint32_t i = b.order[begin + j];
    const RayHit& hit = b.hits[i];
    const Vec3f dir = b.direction(i);
    SurfaceInteraction& s = ms.surfaces[j];
    s = surfaceAt(*scene.mesh, hit, -dir);
    ms.params[j] = own;
    const CameraRay* differentials = nullptr;
    if (b.segment[i] == 1) {
      ms.cameraRays[j] = firstHitDifferentials(scene, b, i);
      differentials = &ms.cameraRays[j];
    }
    MapHit& h = ms.hits[j];
    h.mesh = scene.mesh;
    h.tri = s.primitive;
    h.b1 = s.b1;
    h.b2 = s.b2;
    h.p = s.p;
    h.rayDir = dir;
    h.ng = s.ng;
    h.footprintWidth = b.coneWidth[i] + b.coneSpread[i] * hit.t;
    h.differentials = differentials;
    ms.paramsOf[j] = &ms.params[j];
    ms.normalOf[j] = &s.ns;
  }
  applyMaterialMapsBatch(*scene.textures, texThread, material, ms.hits.data(), n,
                         ms.paramsOf.data(), ms.normalOf.data());
}

// The hits of bucket order[begin, end) of a textured kernel material (RenderScene::
// texturedKernel), their maps applied (prepareMappedSurfaces): those whose mapped material has
// the kernel's lobes (kernelLobes) are shaded there, with the AOVs shadeSegment would record
// for them; the others (a black or over-bright texel) are moved, with their mapped surfaces,
// to the front of the range, for shadeSegment. Returns the end of those.
size_t shadeMappedOnKernel(const RenderScene& scene, PathBatch& b, size_t begin, size_t end,
                           const TraceSettings& t) {
  MappedSurfaces& ms = b.mapped;
  b.kernelIds.clear();
  b.kernelLobes.clear();
  size_t kept = begin;
  KernelMaterial lobes;
  for (size_t j = begin; j < end; ++j) {
    const uint32_t i = b.order[j];
    const MaterialParams& m = ms.params[j - begin];
    if (!kernelLobes(m, lobes)) {
      if (kept != j) {
        b.order[kept] = i;
        ms.surfaces[kept - begin] = ms.surfaces[j - begin];
        ms.params[kept - begin] = m;
      }
      ++kept;
      continue;
    }
    b.kernelIds.push_back(i);
    b.kernelLobes.push_back(lobes);
    if (!b.aovPending[i]) continue;
    SurfaceInteraction s = ms.surfaces[j - begin];
    s.ns = validShadingNormal(s.ng, -b.direction(i), s.ns);  // (as shadeSegment)
    if (b.aovPending[i] & PathBatch::kAovSurface)
      recordSurface(scene, b, i, s.p, s.primitive, true);
    if (b.aovPending[i] & PathBatch::kAovShading) {
      const Bsdf first = buildBsdf(m, s);
      if (first.hasNonDelta()) recordShading(b, i, nonDeltaAlbedo(first), s.ns);
    }
  }
  shadeDiffuse(scene, b, b.kernelIds.data(), int(b.kernelIds.size()), t.maxDepth, t.clampIndirect,
               b.next, b.kernelLobes.data());
  return kept;
}

// The illum 10 matte's light sample at the first matte its camera ray meets (path i, at p with
// geometric normal ng facing the ray): its unshadowed and shadowed sums (obj-mtl-spec.md
// §2.3.5), the shadowed one through the batch's shadow packets when the scene is opaque.
void sampleMatteLight(const RenderScene& scene, PathBatch& b, uint32_t i, const Vec3f& p,
                      const Vec3f& ng, PathSampler& sampler, const EnvironmentSample* envSample,
                      TextureThread* texThread) {
  const LightSet& lights = scene.lights;
  b.matte[i] = 1;
  // Camera dimensions 2-4 (0, 1 are the pixel jitter).
  sampler.startCamera();
  sampler.next2();
  const float uMatteLight = sampler.next1();
  const Vec2f uMattePos = sampler.next2();
  LightSample ls;
  if (lights.empty() || !lights.sample(p, uMatteLight, uMattePos, ls, envSample) || !(ls.pdf > 0) ||
      !mapLightSample(scene, texThread, ls))
    return;
  float c = luminance(ls.Li) * std::max(0.0f, dot(ng, ls.wi)) / ls.pdf;
  if (!(c > 0 && std::isfinite(c))) return;
  b.matteUnshadowed[i] += c;
  if (scene.shadowsNeedTransmittance) {
    b.matteShadowed[i] += c * lightSampleTransmittance(scene, texThread, p, ng, ls);
  } else if (const ShadowRay r = shadowRayTo(p, ng, ls); r.empty) {
    b.matteShadowed[i] += c;
  } else {
    // Opaque scene: queued with the light samples' shadow rays (the path passes through and
    // queues no other this segment); c * 1 and c * 0 are exact, as above.
    queueShadowRay(b, i, r, Vec3f(c, 0.0f, 0.0f));
    b.shadowMatte[i] = 1;
  }
}

// shadeSegment() for a hit on an illum 10 matte without maps, which only needs the hit's point
// and geometric normal: its light sample at the camera ray's first matte, then straight on.
// The same values.
bool passMatte(const RenderScene& scene, PathBatch& b, uint32_t i, TextureThread* texThread,
               const EnvironmentSample* envSample, const PathSampler* aheadSampler) {
  const RayHit& hit = b.hits[i];
  const Vec3f dir = b.direction(i);
  // surfaceAt()'s point and geometric normal, facing the ray.
  const auto [p, facing] = hitPoint(*scene.mesh, hit);
  const Vec3f ng = dot(facing, -dir) > 0 ? facing : -facing;
  const float footprint = b.coneWidth[i] + b.coneSpread[i] * hit.t;
  if (b.segment[i] == 1 && !b.matte[i]) {
    PathSampler sampler = aheadSampler ? *aheadSampler : PathSampler(b.seed[i], b.sample[i]);
    sampleMatteLight(scene, b, i, p, ng, sampler, envSample, texThread);
  }
  if (++b.passes[i] > kMaxPassThroughs) return false;
  b.setRay(i, offsetRayOrigin(p, -ng), dir);
  b.coneWidth[i] = footprint;
  return true;  // same direction, same segment, MIS state unchanged
}

// passMatte() for the lanes' fallback (matte_kernel.h), with its own light sample.
struct MatteContext {
  const RenderScene& scene;
  PathBatch& b;
  TextureThread* texThread;
};
bool passMatteAlone(void* context, uint32_t i) {
  MatteContext& c = *static_cast<MatteContext*>(context);
  return passMatte(c.scene, c.b, i, c.texThread, nullptr, nullptr);
}

// One segment of path i, whose ray has just been intersected: emission, coverage, light
// sampling (the shadow ray is queued when it needs only an occlusion test) and the next
// direction. Returns whether the path goes on. The arithmetic is the scalar path tracer's,
// step for step, so batching changes no bits.
//
// `mappedSurface` and `mappedParams`: the hit's surface and material with the maps applied,
// when tracePaths has worked them out for the hit's whole bucket (prepareMappedSurfaces); the
// values this function would have computed.
bool shadeSegment(const RenderScene& scene, PathBatch& b, uint32_t i, const TraceSettings& t,
                  TextureThread* texThread, const SurfaceInteraction* mappedSurface = nullptr,
                  const MaterialParams* mappedParams = nullptr,
                  const EnvironmentSample* envSample = nullptr,
                  const PathSampler* aheadSampler = nullptr) {
  const int maxDepth = t.maxDepth;
  const RayHit& hit = b.hits[i];
  const LightSet& lights = scene.lights;
  const SceneTextures* textures = scene.textures;
  const bool anyMaps = textures && textures->anyMaps();
  const Vec3f dir = b.direction(i);
  Vec3f L = b.radiance(i), beta = b.beta(i);
  int segment = b.segment[i];
  auto finish = [&] {
    b.setRadiance(i, L);
    return false;
  };
  if (hit.status == RayHit::Status::Untraceable) return finish();  // a bug upstream: end it
  if (hit.status == RayHit::Status::Miss) {
    L += clampIndirect(
        beta * escaped(scene, texThread, dir, b.reflectionMap[i], b.prevDelta[i], b.prevPdfEnv[i]),
        segment, t.clampIndirect);
    return finish();
  }
  const Vec3f wo = -dir;

  if (isLightGeometry(scene, hit.geometry)) {
    // Analytic area lights are emitters only: they absorb whatever reaches them.
    if (segment == 1) b.alpha[i] = 1;
    if (b.aovPending[i] & PathBatch::kAovSurface)
      recordSurface(scene, b, i, b.origin(i) + dir * hit.t, 0, false);
    const bool quad = hit.geometry == scene.quadLightGeometry;
    int index = quad ? lights.quadTriangleLight(hit.primitive) : lights.sphereLight(hit.primitive);
    if (index >= 0) {
      Vec3f p = b.origin(i) + dir * hit.t;
      const Light& l = lights.light(size_t(index));
      Vec3f n = quad ? l.normal : normalize(p - l.position);
      float w = b.prevDelta[i]
                    ? 1.0f
                    : powerHeuristic(b.prevPdfTraced[i], lights.pdfArea(index, b.prevP(i), p, n));
      L += clampIndirect(beta * lights.emitted(index, n, wo) * w, segment, t.clampIndirect);
    }
    return finish();
  }

  SurfaceInteraction s = mappedSurface ? *mappedSurface : surfaceAt(*scene.mesh, hit, wo);
  const float footprint = b.coneWidth[i] + b.coneSpread[i] * hit.t;
  PathSampler sampler = aheadSampler ? *aheadSampler : PathSampler(b.seed[i], b.sample[i]);
  MaterialParams mapped;
  const MaterialParams* material = &scene.materials[s.material];
  if (anyMaps) {
    if (mappedParams) {
      material = mappedParams;
    } else {
      // Exact differentials until the camera ray first scatters (pass-throughs keep it
      // straight).
      CameraRay cameraRay;
      if (segment == 1) cameraRay = firstHitDifferentials(scene, b, i);
      material = &materialAt(scene, texThread, s, dir, footprint,
                             segment == 1 ? &cameraRay : nullptr, mapped);
    }
    // A perturbed normal facing away from the viewer would make the surface black there.
    s.ns = validShadingNormal(s.ng, wo, s.ns);
  }

  const MaterialParams& m = *material;
  if (m.pbr.enabled && m.pbr.anisotropic()) s.tangent = tangentAt(*scene.mesh, s);

  // Pass straight through: the shadow matte always, dissolved surfaces with probability 1 - d.
  bool passThrough = m.matte;
  if (m.matte && segment == 1 && !b.matte[i])
    sampleMatteLight(scene, b, i, s.p, s.ng, sampler, envSample, texThread);
  if (!passThrough && m.hasCoverage())
    passThrough = sampler.hashed(uint32_t(segment), uint32_t(b.passes[i])) >=
                  clamp01(m.dissolve(dot(s.ns, wo)));
  if (passThrough) {
    if (++b.passes[i] > kMaxPassThroughs) return finish();
    b.setRay(i, offsetRayOrigin(s.p, -s.ng), dir);
    b.coneWidth[i] = footprint;
    b.setRadiance(i, L);
    return true;  // same direction, same segment, MIS state unchanged
  }
  if (segment == 1) b.alpha[i] = 1;
  if (b.aovPending[i] & PathBatch::kAovSurface) recordSurface(scene, b, i, s.p, s.primitive, true);
  if (b.aovPending[i] & PathBatch::kAovShading) {
    if (m.unlit) {
      recordShading(b, i, m.kd * s.kdScale, s.ns);
    } else {
      const Bsdf first = buildBsdf(m, s);
      if (first.hasNonDelta()) recordShading(b, i, nonDeltaAlbedo(first), s.ns);
    }
  }

  if (m.emissive() && s.front) {
    int index = lights.meshTriangleLight(hit.primitive);
    float w =
        (b.prevDelta[i] || index < 0)
            ? 1.0f
            : powerHeuristic(b.prevPdfTraced[i], lights.pdfArea(index, b.prevP(i), s.p, s.ng));
    // Coverage already chose this surface with probability d; thin glass has no coverage,
    // so its emission is scaled by d directly (obj-mtl-spec.md §4.1).
    L += clampIndirect(beta * m.ke * (m.thinGlass ? m.d : 1.0f) * w, segment, t.clampIndirect);
  }
  if (m.unlit) {
    // illum 0: constant radiance Kd, no scattering, not in the light list (so no MIS weight).
    L += clampIndirect(beta * m.kd * s.kdScale, segment, t.clampIndirect);
    return finish();
  }
  if (segment >= maxDepth) return finish();

  // Fixed dimension layout per bounce, whatever branches are taken.
  sampler.startBounce(segment - 1);
  const float uLight = sampler.next1();
  const Vec2f uLightPos = sampler.next2();
  const float uLobe = sampler.next1();
  const Vec2f uDir = sampler.next2();
  const float uRoulette = sampler.next1();

  const Bsdf bsdf = buildBsdf(m, s);

  LdSample ld;
  if (bsdf.hasNonDelta() && sampleLd(scene, texThread, s, bsdf, uLight, uLightPos, ld, envSample)) {
    if (scene.shadowsNeedTransmittance) {
      float T = lightSampleTransmittance(scene, texThread, s.p, s.ng, ld.light);
      if (T > 0)
        L += clampIndirect(beta * ld.f * ld.light.Li * (T * ld.misWeight / ld.light.pdf),
                           segment + 1, t.clampIndirect);
    } else {
      // Opaque scene: a plain occlusion test, queued for the batch's packets. T is 1 when
      // unblocked, and 1 * w is exact, so the contribution is the same bits as above.
      const Vec3f contribution = clampIndirect(
          beta * ld.f * ld.light.Li * (ld.misWeight / ld.light.pdf), segment + 1, t.clampIndirect);
      ShadowRay r = shadowRayTo(s.p, s.ng, ld.light);
      if (r.empty)
        L += contribution;
      else
        queueShadowRay(b, i, r, contribution);
    }
  }
  b.setRadiance(i, L);

  BsdfSample bs;
  if (!bsdf.sample(wo, uLobe, uDir, bs)) return false;
  beta *= bs.weight;
  if (isBlack(beta) || !isFinite(beta)) return false;
  b.coneWidth[i] = footprint;
  if (bs.isStraightOn()) {
    // Thin glass lets the ray go on unchanged: like coverage, the MIS state of the previous
    // scattering vertex still describes how this direction was chosen.
    b.setRay(i, offsetRayOrigin(s.p, -s.ng), dir);
    b.setBeta(i, beta);
    b.segment[i] = segment + 1;
    return true;
  }
  b.prevDelta[i] = bs.isDelta();
  b.prevPdfEnv[i] = bs.pdfEnv;
  b.prevPdfTraced[i] = bs.pdfTraced;
  b.prevPx[i] = s.p.x, b.prevPy[i] = s.p.y, b.prevPz[i] = s.p.z;
  b.reflectionMap[i] = bs.isReflectionMapped() ? m.reflectionMap : -1;
  // Bounces that are not delta widen the footprint, by the width of the lobe they sampled.
  if (!bs.isDelta()) b.coneSpread[i] += coneSpreadOfBounce(bs.pdf);

  if (bs.isTraceOff()) {
    // Ray trace off (illum 8, 9): the reflection sees only `refl` or the environment. The
    // shadow ray queued above is added first, as the scalar tracer did.
    b.setBeta(i, beta);
    b.segment[i] = -segment;  // marks "add the escaped radiance after the shadow rays"
    b.setRay(i, s.p, bs.wi);
    return true;
  }

  if (segment >= kRouletteStart) {
    float survive = std::min(1.0f, maxComponent(beta));
    if (uRoulette >= survive) return false;
    beta /= survive;
  }
  b.setRay(i, offsetRayOrigin(s.p, dot(bs.wi, s.ng) > 0 ? s.ng : -s.ng), bs.wi);
  b.setBeta(i, beta);
  b.segment[i] = segment + 1;
  return true;
}

// The environment samples the paths of bucket order[begin, end) (hits on `material`) will draw
// for their light sample, all at once (Environment::sampleMany overlaps the map searches'
// cache misses): from the camera dimensions for a matte's first hit, else from the bounce's.
// A path that ends up not sampling a light (coverage, depth) leaves its sample unused.
void sampleEnvironmentAhead(const RenderScene& scene, PathBatch& b, size_t begin, size_t end,
                            uint32_t material, int maxDepth) {
  const size_t n = end - begin;
  b.envU.clear();
  b.envSamplers.clear();
  b.envSlot.resize(n);
  const bool matte = scene.materials[material].matte;
  for (size_t j = 0; j < n; ++j) {
    const uint32_t i = b.order[begin + j];
    const int segment = b.segment[i];
    PathSampler sampler(b.seed[i], b.sample[i]);
    b.envSlot[j] = -1;  // this path draws no light sample
    if (matte) {
      if (segment != 1 || b.matte[i]) continue;
      sampler.startCamera();  // as shadeSegment: dimensions 3-4
      sampler.next2();
      sampler.next1();
    } else {
      if (segment >= maxDepth) continue;
      sampler.startBounce(segment - 1);  // dimensions 1-2 of the bounce
      sampler.next1();
    }
    b.envSlot[j] = int32_t(b.envU.size());
    b.envU.push_back(sampler.next2());
    b.envSamplers.push_back(sampler);  // its dimension groups, filled, for shadeSegment
  }
  b.envSamples.resize(b.envU.size());
  scene.lights.environment().sampleMany(b.envU.data(), int(b.envU.size()), b.envSamples.data());
}

// shadeSegment's escape for the rays of bucket order[begin, end) that left the scene and see
// the environment map (no refl map): the map looked up for all of them at once
// (Environment::radianceMany), then escaped()'s MIS weight and the radiance added, in
// shadeSegment's order of operations.
void escapeToMap(const RenderScene& scene, PathBatch& b, size_t begin, size_t end,
                 const TraceSettings& t) {
  b.escapeIds.clear();
  b.escapeDirections.clear();
  for (size_t j = begin; j < end; ++j) {
    const uint32_t i = b.order[j];
    if (!escapesToEnvironment(b, i)) continue;
    b.escapeIds.push_back(i);
    b.escapeDirections.push_back(b.direction(i));
  }
  const int n = int(b.escapeIds.size());
  b.escapeRadiance.resize(size_t(n));
  b.escapePdf.resize(size_t(n));
  scene.lights.environment().radianceMany(b.escapeDirections.data(), n, b.escapeRadiance.data(),
                                          b.escapePdf.data());
  for (int k = 0; k < n; ++k) {
    const uint32_t i = b.escapeIds[size_t(k)];
    const Vec3f L = environmentSeen(scene, b.escapeRadiance[size_t(k)], b.escapePdf[size_t(k)],
                                    b.prevDelta[i], b.prevPdfEnv[i]);
    b.setRadiance(i, b.radiance(i) + clampIndirect(b.beta(i) * L, b.segment[i], t.clampIndirect));
  }
}

}  // namespace

void resetPaths(const RenderScene& scene, PathBatch& b, uint32_t begin, uint32_t count,
                uint8_t aovs) {
  const auto fill = [&](auto& v, auto value) { std::fill_n(v.begin() + begin, count, value); };
  for (auto* v : {&b.betaR, &b.betaG, &b.betaB}) fill(*v, 1.0f);
  for (auto* v : {&b.lR, &b.lG, &b.lB, &b.prevPdfEnv, &b.prevPdfTraced, &b.prevPx, &b.prevPy,
                  &b.prevPz, &b.alpha, &b.matteUnshadowed, &b.matteShadowed})
    fill(*v, 0.0f);
  fill(b.segment, 1);
  fill(b.passes, 0);
  fill(b.prevDelta, uint8_t(1));  // the camera ray sees emitters with full weight
  fill(b.coneWidth, scene.cameraFootprint);
  fill(b.coneSpread, scene.cameraSpread);
  fill(b.reflectionMap, -1);
  fill(b.matte, uint8_t(0));
  fill(b.aovPending, aovs);
  fill(b.aovHas, uint8_t(0));
}

void tracePaths(const RenderScene& scene, PathBatch& b, const TraceSettings& t,
                TextureThread* texThread) {
  if (scene.classic) {
    traceClassic(scene, b, t.maxDepth, texThread);
    return;
  }
  b.live.clear();
  for (uint32_t i = 0; i < uint32_t(b.count); ++i) b.live.push_back(i);
  const size_t materials = std::max<size_t>(1, scene.materials.size());
  std::vector<uint32_t>& counts = b.materialCounts;
  // Shading is grouped by material (a counting sort on the hit: bucket 0 misses and light
  // geometry, bucket 1 every hit the SIMD kernel shades, whatever its material, so that its
  // lanes stay full; then one bucket per other material, whose data then stays in cache).
  constexpr uint32_t kMisses = 0, kKernel = 1, kFirstMaterial = 2;
  std::vector<uint32_t>& bucketOf = b.materialBuckets;  // by material
  bucketOf.resize(materials);
  for (size_t m = 0; m < materials; ++m)
    bucketOf[m] = m < scene.diffuseKernel.size() && scene.diffuseKernel[m]
                      ? kKernel
                      : kFirstMaterial + uint32_t(m);
  // Environment maps: the light samples' map searches of a bucket are made together.
  const Environment& env = scene.lights.environment();
  const bool sampleEnvironmentFirst = scene.lights.environmentLight() >= 0 && env.active() &&
                                      !env.isUniform() &&
                                      scene.lights.environmentSelection() >= 0.25f;
  const bool escapesToMap = env.active() && !env.isUniform();
  bool coherent = true;  // camera rays
  while (!b.live.empty()) {
    const int n = int(b.live.size());
    RayArrays rays = b.rays();
    if (scene.mattesHidden && !coherent) {
      // Only a camera path's first matte is seen (RenderScene::mattesHidden); the camera
      // rays, all before theirs, see everything.
      for (uint32_t i : b.live)
        b.rayMask[i] = b.segment[i] == 1 && !b.matte[i] ? kRaySeesEverything : kRaySkipsHidden;
      rays.mask = b.rayMask.data();
    }
    scene.rays.intersect(rays, b.live.data(), n, b.hits.data(), coherent);
    coherent = false;

    counts.assign(materials + kFirstMaterial + 1, 0);
    auto key = [&](uint32_t i) -> size_t {
      const RayHit& h = b.hits[i];
      if (h.status != RayHit::Status::Hit || h.geometry != scene.meshGeometry) return kMisses;
      return bucketOf[scene.mesh->materialIds[h.primitive]];
    };
    // On large meshes the hit triangles are cache misses at shading: fetch their indices now
    // and, once the sort below has run, the vertices they name.
    const bool prefetch = scene.mesh && scene.mesh->triangleCount() > kPrefetchTriangles;
    if (prefetch)
      for (uint32_t i : b.live)
        if (b.hits[i].status == RayHit::Status::Hit && b.hits[i].geometry == scene.meshGeometry)
          __builtin_prefetch(&scene.mesh->indices[3 * b.hits[i].primitive]);
    // Each path's bucket, worked out once for both passes of the sort, and counted in four
    // interleaved histograms: runs of one bucket would otherwise make each increment wait for
    // the last one's store.
    const size_t buckets = counts.size();
    b.bucketKeys.resize(size_t(n));
    b.bucketCounts.assign(4 * buckets, 0);
    for (int j = 0; j < n; ++j) {
      const uint32_t k = uint32_t(key(b.live[size_t(j)]));
      b.bucketKeys[size_t(j)] = k;
      ++b.bucketCounts[size_t(j & 3) * buckets + k + 1];
    }
    for (size_t k = 0; k < buckets; ++k)
      counts[k] = b.bucketCounts[k] + b.bucketCounts[buckets + k] +
                  b.bucketCounts[2 * buckets + k] + b.bucketCounts[3 * buckets + k];
    for (size_t k = 1; k < counts.size(); ++k) counts[k] += counts[k - 1];
    b.order.resize(size_t(n));
    for (int j = 0; j < n; ++j) b.order[counts[b.bucketKeys[size_t(j)]]++] = b.live[size_t(j)];
    if (prefetch)
      for (uint32_t i : b.live)
        if (b.hits[i].status == RayHit::Status::Hit && b.hits[i].geometry == scene.meshGeometry)
          for (int k = 0; k < 3; ++k)
            __builtin_prefetch(
                &scene.mesh->positions[scene.mesh->indices[3 * b.hits[i].primitive + k]]);

    b.shadowIds.clear();
    // Bucket k is order[end(k - 1), end(k)).
    b.next.clear();
    for (size_t k = 0, begin = 0; k + 1 < counts.size(); begin = counts[k], ++k) {
      size_t end = counts[k];
      if (end == begin) continue;
      if (k == kKernel) {
        // Kernel materials are opaque, without maps, Lambert with or without a GGX lobe: the
        // AOVs are the hit's own, the albedo their lobes' weights (as nonDeltaAlbedo()).
        if (t.aovs)
          for (size_t j = begin; j < end; ++j) {
            const uint32_t i = b.order[j];
            if (!b.aovPending[i]) continue;
            if (b.aovPending[i] == PathBatch::kAovSurface) {  // (the point is all it needs)
              recordSurface(scene, b, i, hitPosition(*scene.mesh, b.hits[i]), b.hits[i].primitive,
                            true);
              continue;
            }
            const SurfaceInteraction si = surfaceAt(*scene.mesh, b.hits[i], -b.direction(i));
            if (b.aovPending[i] & PathBatch::kAovSurface)
              recordSurface(scene, b, i, si.p, si.primitive, true);
            if (b.aovPending[i] & PathBatch::kAovShading)
              recordShading(
                  b, i,
                  scene.kernelMaterials[si.material].kd + scene.kernelMaterials[si.material].ks,
                  si.ns);
          }
        shadeDiffuse(scene, b, b.order.data() + begin, int(end - begin), t.maxDepth,
                     t.clampIndirect, b.next);
        continue;
      }
      if (k == kMisses && escapesToMap) {
        escapeToMap(scene, b, begin, end, t);
        for (size_t j = begin; j < end; ++j)
          if (!escapesToEnvironment(b, b.order[j]) &&
              shadeSegment(scene, b, b.order[j], t, texThread))
            b.next.push_back(b.order[j]);
        continue;
      }
      // A textured material: its maps for the whole bucket first, map by map.
      const uint32_t material = uint32_t(k - kFirstMaterial);
      const bool batchMaps = k >= kFirstMaterial && scene.textures && scene.textures->anyMaps() &&
                             scene.textures->maps(material).any;
      if (batchMaps) prepareMappedSurfaces(scene, b, begin, end, material, texThread);
      // (What the kernel leaves is shaded below.)
      if (batchMaps && material < scene.texturedKernel.size() && scene.texturedKernel[material])
        end = shadeMappedOnKernel(scene, b, begin, end, t);
      const bool plainMatte = k >= kFirstMaterial && scene.materials[material].matte &&
                              !batchMaps && !scene.materials[material].pbr.enabled;
      if (plainMatte && scene.laneLights) {
        MatteContext context{scene, b, texThread};
        passMattes(scene, b, b.order.data() + begin, int(end - begin), kMaxPassThroughs, b.next,
                   &passMatteAlone, &context);
        continue;
      }
      const bool envAhead = k >= kFirstMaterial && sampleEnvironmentFirst;
      if (envAhead) sampleEnvironmentAhead(scene, b, begin, end, material, t.maxDepth);
      if (plainMatte) {
        for (size_t j = begin; j < end; ++j) {
          const int32_t slot = envAhead ? b.envSlot[j - begin] : -1;
          if (passMatte(scene, b, b.order[j], texThread,
                        slot >= 0 ? &b.envSamples[size_t(slot)] : nullptr,
                        slot >= 0 ? &b.envSamplers[size_t(slot)] : nullptr))
            b.next.push_back(b.order[j]);
        }
        continue;
      }
      for (size_t j = begin; j < end; ++j) {
        const SurfaceInteraction* s = batchMaps ? &b.mapped.surfaces[j - begin] : nullptr;
        const MaterialParams* m = batchMaps ? &b.mapped.params[j - begin] : nullptr;
        const int32_t slot = envAhead ? b.envSlot[j - begin] : -1;
        const EnvironmentSample* e = slot >= 0 ? &b.envSamples[size_t(slot)] : nullptr;
        const PathSampler* sampler = slot >= 0 ? &b.envSamplers[size_t(slot)] : nullptr;
        if (shadeSegment(scene, b, b.order[j], t, texThread, s, m, e, sampler))
          b.next.push_back(b.order[j]);
      }
    }
    b.live.swap(b.next);
    size_t kept = 0;

    if (!b.shadowIds.empty()) {
      scene.rays.occluded(b.shadowRays(), b.shadowIds.data(), int(b.shadowIds.size()),
                          b.blocked.data());
      for (uint32_t i : b.shadowIds) {
        if (b.shadowMatte[i]) {
          b.shadowMatte[i] = 0;
          if (!b.blocked[i]) b.matteShadowed[i] += b.shR[i];
        } else if (!b.blocked[i]) {
          b.setRadiance(i, b.radiance(i) + Vec3f(b.shR[i], b.shG[i], b.shB[i]));
        }
      }
    }
    // Ray trace off: the escaped radiance follows the shadow ray's, as in the scalar order.
    for (uint32_t i : b.live) {
      if (b.segment[i] < 0) {
        b.setRadiance(
            i, b.radiance(i) + clampIndirect(b.beta(i) * escaped(scene, texThread, b.direction(i),
                                                                 b.reflectionMap[i], b.prevDelta[i],
                                                                 b.prevPdfEnv[i]),
                                             1 - b.segment[i], t.clampIndirect));
        continue;
      }
      b.live[kept++] = i;
    }
    b.live.resize(kept);
  }
}

}  // namespace illum
