#include "integrators/path_tracer.h"

#include "core/warp.h"

namespace illum {

namespace {

// Russian roulette starts after this many segments (DESIGN.md §6).
constexpr int kRouletteStart = 4;
// Bound on surfaces a path (or shadow ray) may pass straight through, so that stacks of
// dissolved sheets cannot loop forever.
constexpr int kMaxPassThroughs = 256;

struct SurfacePoint {
  Vec3f p;
  Vec3f ng;  // geometric normal, flipped to the side the ray came from
  Vec3f ns;  // shading normal, on the same side as ng
  bool front = true;
  uint32_t material = 0;
  Vec3f kdScale{1.0f};
};

SurfacePoint meshSurface(const TriangleMesh& mesh, const RayHit& hit, const Vec3f& wo) {
  SurfacePoint s;
  const uint32_t t = hit.primitive;
  const uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1],
                 i2 = mesh.indices[3 * t + 2];
  const Vec3f &p0 = mesh.positions[i0], &p1 = mesh.positions[i1], &p2 = mesh.positions[i2];
  const float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  // Interpolating the vertices is more precise than origin + t * direction.
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.ng = normalize(cross(p1 - p0, p2 - p0));
  s.ns = s.ng;
  const int32_t n0 = mesh.normalIndices[3 * t], n1 = mesh.normalIndices[3 * t + 1],
                n2 = mesh.normalIndices[3 * t + 2];
  if (n0 >= 0 && n1 >= 0 && n2 >= 0) {
    Vec3f n = normalize(mesh.normals[size_t(n0)] * b0 + mesh.normals[size_t(n1)] * b1 +
                        mesh.normals[size_t(n2)] * b2);
    if (lengthSquared(n) > 0) s.ns = n;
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
  return s;
}

bool isLightGeometry(const RenderScene& scene, uint32_t geometry) {
  return geometry == scene.quadLightGeometry || geometry == scene.sphereLightGeometry;
}

// Transmittance of a shadow ray through the light sample's path, with the ray end pulled off
// area lights so it never hits the light it aims at.
float lightSampleTransmittance(const RenderScene& scene, const Vec3f& p, const Vec3f& ng,
                               const LightSample& ls) {
  Vec3f origin = offsetRayOrigin(p, dot(ls.wi, ng) > 0 ? ng : -ng);
  if (!std::isfinite(ls.distance)) return shadowTransmittance(scene, origin, ls.wi, INFINITY);
  Vec3f target = ls.lightPoint;
  if (!isBlack(ls.lightNormal))
    target = offsetRayOrigin(ls.lightPoint,
                             dot(ls.lightNormal, ls.wi) < 0 ? ls.lightNormal : -ls.lightNormal);
  Vec3f d = target - origin;
  float dist = length(d);
  if (!(dist > 0)) return 1;
  return shadowTransmittance(scene, origin, d / dist, dist * (1 - 1e-4f));
}

// Radiance seen by a ray leaving the scene: the `refl` map of the specular lobe that sent it
// (no MIS: light sampling never covers it), else the environment, MIS-weighted against
// environment light sampling with the pdf of the lobes that see the environment.
Vec3f escaped(const RenderScene& scene, Textures::Perthread* thread, const Vec3f& dir,
              int reflectionMap, bool prevDelta, float prevPdfEnv) {
  if (reflectionMap >= 0) return scene.textures->reflectionRadiance(thread, reflectionMap, dir);
  const Environment& env = scene.lights.environment();
  if (!env.active()) return Vec3f(0.0f);
  float w = prevDelta ? 1.0f : powerHeuristic(prevPdfEnv, scene.lights.pdfEnvironment(dir));
  return env.radiance(dir) * w;
}

}  // namespace

float shadowTransmittance(const RenderScene& scene, const Vec3f& origin, const Vec3f& dir,
                          float distance) {
  if (!scene.anyShadowTransparent) return scene.rays.occluded(origin, dir, distance) ? 0.0f : 1.0f;
  float T = 1;
  Vec3f o = origin;
  float remaining = distance;
  for (int pass = 0; pass < kMaxPassThroughs; ++pass) {
    RayHit hit;
    if (!scene.rays.intersect(o, dir, remaining, hit)) return T;
    if (isLightGeometry(scene, hit.geometry)) return 0;
    SurfacePoint s = meshSurface(*scene.mesh, hit, -dir);
    MaterialParams m = scene.materials[s.material];
    if (!m.shadowTransparent()) return 0;
    if (m.dissolveMapped)  // map_d: the coverage varies over the surface
      applyMaterialMaps(*scene.textures, scene.textures->textures().threadInfo(), *scene.mesh,
                        hit.primitive, hit.u, hit.v, s.p, dir, 0.0f, nullptr, m, s.ns, s.ng);
    if (!m.matte) T *= 1 - clamp01(m.dissolve(dot(s.ns, dir)));
    if (T <= 0) return 0;
    Vec3f next = offsetRayOrigin(s.p, -s.ng);
    if (std::isfinite(remaining)) remaining -= length(next - o);
    if (remaining <= 0) return T;
    o = next;
  }
  return 0;  // too many layers: treat as blocked
}

PathResult tracePath(const RenderScene& scene, const CameraRay& cameraRay, PathSampler& sampler,
                     int maxDepth) {
  PathResult result;
  Vec3f L(0.0f), beta(1.0f);
  Vec3f origin = cameraRay.origin, dir = cameraRay.direction;
  bool prevDelta = true;                    // the camera ray sees emitters with full weight
  float prevPdfEnv = 0, prevPdfTraced = 0;  // BSDF pdfs of the last scattering direction
  Vec3f prevP;
  const LightSet& lights = scene.lights;
  int passes = 0;
  const SceneTextures* textures = scene.textures;
  Textures::Perthread* texThread = textures ? textures->textures().threadInfo() : nullptr;
  const bool anyMaps = textures && textures->anyMaps();
  // Ray cone for texture footprints (an approximation of ray differentials).
  float coneWidth = scene.cameraFootprint, coneSpread = scene.cameraSpread;
  int reflectionMap = -1;  // the `refl` an escaping ray would see (set by specular lobes)

  for (int segment = 1;;) {
    RayHit hit;
    if (!rayIsTraceable(origin, dir, INFINITY)) break;  // a bug upstream: end, never abort
    if (!scene.rays.intersect(origin, dir, INFINITY, hit)) {
      L += beta * escaped(scene, texThread, dir, reflectionMap, prevDelta, prevPdfEnv);
      break;
    }
    const Vec3f wo = -dir;

    if (isLightGeometry(scene, hit.geometry)) {
      // Analytic area lights are emitters only: they absorb whatever reaches them.
      if (segment == 1) result.alpha = 1;
      const bool quad = hit.geometry == scene.quadLightGeometry;
      int index =
          quad ? lights.quadTriangleLight(hit.primitive) : lights.sphereLight(hit.primitive);
      if (index >= 0) {
        Vec3f p = origin + dir * hit.t;
        const Light& l = lights.light(size_t(index));
        Vec3f n = quad ? l.normal : normalize(p - l.position);
        float w =
            prevDelta ? 1.0f : powerHeuristic(prevPdfTraced, lights.pdfArea(index, prevP, p, n));
        L += beta * lights.emitted(index, n, wo) * w;
      }
      break;
    }

    SurfacePoint s = meshSurface(*scene.mesh, hit, wo);
    MaterialParams m = scene.materials[s.material];
    const float footprint = coneWidth + coneSpread * hit.t;
    if (anyMaps) {
      // Exact differentials until the camera ray first scatters (pass-throughs keep it straight).
      applyMaterialMaps(*textures, texThread, *scene.mesh, hit.primitive, hit.u, hit.v, s.p, dir,
                        footprint, segment == 1 ? &cameraRay : nullptr, m, s.ns, s.ng);
      // A perturbed normal facing away from the viewer would make the surface black there:
      // tilt it back until the viewer is just above its horizon.
      const float c = dot(s.ns, wo);
      if (c < 0.02f) s.ns = normalize(s.ns + wo * (0.02f - c));
    }

    // Pass straight through: the shadow matte always, dissolved surfaces with probability 1 - d.
    bool passThrough = m.matte;
    if (m.matte && segment == 1 && !result.matte) {
      result.matte = true;
      // Camera dimensions 2-4 (0, 1 are the pixel jitter drawn by the caller).
      sampler.startCamera();
      sampler.next2();
      const float uMatteLight = sampler.next1();
      const Vec2f uMattePos = sampler.next2();
      LightSample ls;
      if (!lights.empty() && lights.sample(s.p, uMatteLight, uMattePos, ls) && ls.pdf > 0) {
        float c = luminance(ls.Li) * std::max(0.0f, dot(s.ng, ls.wi)) / ls.pdf;
        if (c > 0 && std::isfinite(c)) {
          result.matteUnshadowed += c;
          result.matteShadowed += c * lightSampleTransmittance(scene, s.p, s.ng, ls);
        }
      }
    }
    if (!passThrough && m.hasCoverage())
      passThrough =
          sampler.hashed(uint32_t(segment), uint32_t(passes)) >= clamp01(m.dissolve(dot(s.ns, wo)));
    if (passThrough) {
      if (++passes > kMaxPassThroughs) break;
      origin = offsetRayOrigin(s.p, -s.ng);
      coneWidth = footprint;
      continue;  // same direction, same segment, MIS state unchanged
    }
    if (segment == 1) result.alpha = 1;

    if (m.emissive() && s.front) {
      int index = lights.meshTriangleLight(hit.primitive);
      float w = (prevDelta || index < 0)
                    ? 1.0f
                    : powerHeuristic(prevPdfTraced, lights.pdfArea(index, prevP, s.p, s.ng));
      // Coverage already chose this surface with probability d; thin glass has no coverage,
      // so its emission is scaled by d directly (obj-mtl-spec.md §4.1).
      L += beta * m.ke * (m.thinGlass ? m.d : 1.0f) * w;
    }
    if (m.unlit) {
      // illum 0: constant radiance Kd, no scattering, not in the light list (so no MIS weight).
      L += beta * m.kd * s.kdScale;
      break;
    }
    if (segment >= maxDepth) break;

    // Fixed dimension layout per bounce, whatever branches are taken.
    sampler.startBounce(segment - 1);
    const float uLight = sampler.next1();
    const Vec2f uLightPos = sampler.next2();
    const float uLobe = sampler.next1();
    const Vec2f uDir = sampler.next2();
    const float uRoulette = sampler.next1();

    ShadingContext ctx;
    ctx.ns = s.ns;
    ctx.ng = s.ng;
    ctx.wo = wo;
    ctx.front = s.front;
    ctx.kdScale = s.kdScale;
    const Bsdf bsdf = buildBsdf(m, ctx);

    if (bsdf.hasNonDelta() && !lights.empty()) {
      LightSample ls;
      if (lights.sample(s.p, uLight, uLightPos, ls) && ls.pdf > 0) {
        // Only the lobes whose rays could have reached this light share its MIS weight:
        // trace-off lobes never reach geometry, refl-mapped lobes never the environment (and
        // do not see it at all: their escaping rays see the refl map).
        const BsdfEval e = bsdf.evalAll(wo, ls.wi);
        const Vec3f f = ls.environment ? e.fEnv : e.f;
        if (!isBlack(f)) {
          float T = lightSampleTransmittance(scene, s.p, s.ng, ls);
          if (T > 0) {
            float w =
                ls.delta ? 1.0f : powerHeuristic(ls.pdf, ls.environment ? e.pdfEnv : e.pdfTraced);
            L += beta * f * ls.Li * (T * w / ls.pdf);
          }
        }
      }
    }

    BsdfSample bs;
    if (!bsdf.sample(wo, uLobe, uDir, bs)) break;
    beta *= bs.weight;
    if (isBlack(beta) || !isFinite(beta)) break;
    coneWidth = footprint;
    if (bs.straightOn) {
      // Thin glass lets the ray go on unchanged: like coverage, the MIS state of the previous
      // scattering vertex still describes how this direction was chosen.
      origin = offsetRayOrigin(s.p, -s.ng);
      ++segment;
      continue;
    }
    prevDelta = bs.delta;
    prevPdfEnv = bs.pdfEnv;
    prevPdfTraced = bs.pdfTraced;
    prevP = s.p;
    reflectionMap = bs.reflectionMapped ? m.reflectionMap : -1;
    // Rough bounces widen the footprint (filtering matters little after them).
    if (!bs.delta) coneSpread += 0.1f;

    if (bs.traceOff) {
      // Ray trace off (illum 8, 9): the reflection sees only `refl` or the environment.
      L += beta * escaped(scene, texThread, bs.wi, reflectionMap, prevDelta, prevPdfEnv);
      break;
    }

    if (segment >= kRouletteStart) {
      float survive = std::min(1.0f, maxComponent(beta));
      if (uRoulette >= survive) break;
      beta /= survive;
    }
    origin = offsetRayOrigin(s.p, dot(bs.wi, s.ng) > 0 ? s.ng : -s.ng);
    dir = bs.wi;
    ++segment;
  }
  result.radiance = L;
  return result;
}

}  // namespace illum
