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
    const SurfacePoint s = meshSurface(*scene.mesh, hit, -dir);
    const MaterialParams& m = scene.materials[s.material];
    if (!m.shadowTransparent()) return 0;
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
  bool prevDelta = true;  // the camera ray sees emitters with full weight
  float prevPdf = 0, prevPdfTraced = 0;
  Vec3f prevP;
  const LightSet& lights = scene.lights;
  int passes = 0;

  sampler.startCamera();
  sampler.next2();  // the pixel jitter, drawn by the caller
  const float uMatteLight = sampler.next1();
  const Vec2f uMattePos = sampler.next2();

  for (int segment = 1;;) {
    RayHit hit;
    if (!scene.rays.intersect(origin, dir, INFINITY, hit)) {
      const Environment& env = lights.environment();
      if (env.active()) {
        float w = prevDelta ? 1.0f : powerHeuristic(prevPdf, lights.pdfEnvironment(dir));
        L += beta * env.radiance(dir) * w;
      }
      break;
    }
    const Vec3f wo = -dir;

    if (isLightGeometry(scene, hit.geometry)) {
      // Analytic area lights are emitters only: they absorb whatever reaches them.
      if (segment == 1) result.alpha = 1;
      const bool quad = hit.geometry == scene.quadLightGeometry;
      int index = quad ? lights.quadTriangleLight(hit.primitive) : lights.sphereLight(hit.primitive);
      if (index >= 0) {
        Vec3f p = origin + dir * hit.t;
        const Light& l = lights.light(size_t(index));
        Vec3f n = quad ? l.normal : normalize(p - l.position);
        float w = prevDelta ? 1.0f
                            : powerHeuristic(prevPdfTraced, lights.pdfArea(index, prevP, p, n));
        L += beta * lights.emitted(index, n, wo) * w;
      }
      break;
    }

    const SurfacePoint s = meshSurface(*scene.mesh, hit, wo);
    const MaterialParams& m = scene.materials[s.material];

    // Pass straight through: the shadow matte always, dissolved surfaces with probability 1 - d.
    bool passThrough = m.matte;
    if (m.matte && segment == 1 && !result.matte) {
      result.matte = true;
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
      passThrough = sampler.hashed(uint32_t(segment), uint32_t(passes)) >=
                    clamp01(m.dissolve(dot(s.ns, wo)));
    if (passThrough) {
      if (++passes > kMaxPassThroughs) break;
      origin = offsetRayOrigin(s.p, -s.ng);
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
        float bsdfPdf = 0, bsdfPdfTraced = 0;
        Vec3f f = bsdf.eval(wo, ls.wi, &bsdfPdf, &bsdfPdfTraced);
        if (!isBlack(f)) {
          float T = lightSampleTransmittance(scene, s.p, s.ng, ls);
          if (T > 0) {
            // Rays of trace-off lobes never reach geometry lights, only the environment.
            float w = ls.delta ? 1.0f
                               : powerHeuristic(ls.pdf, ls.environment ? bsdfPdf : bsdfPdfTraced);
            L += beta * f * ls.Li * (T * w / ls.pdf);
          }
        }
      }
    }

    BsdfSample bs;
    if (!bsdf.sample(wo, uLobe, uDir, bs)) break;
    beta *= bs.weight;
    if (isBlack(beta) || !isFinite(beta)) break;
    if (bs.straightOn) {
      // Thin glass lets the ray go on unchanged: like coverage, the MIS state of the previous
      // scattering vertex still describes how this direction was chosen.
      origin = offsetRayOrigin(s.p, -s.ng);
      ++segment;
      continue;
    }
    prevDelta = bs.delta;
    prevPdf = bs.pdf;
    prevPdfTraced = bs.traceOff ? 0.0f : bs.pdf;
    if (!bs.delta && !bs.traceOff) {
      float total = 0, traced = 0;
      bsdf.eval(wo, bs.wi, &total, &traced);
      prevPdfTraced = traced;
    }
    prevP = s.p;

    if (bs.traceOff) {
      // Ray trace off (illum 8, 9): the reflection sees the environment only, never geometry.
      const Environment& env = lights.environment();
      if (env.active()) {
        float w = prevDelta ? 1.0f : powerHeuristic(prevPdf, lights.pdfEnvironment(bs.wi));
        L += beta * env.radiance(bs.wi) * w;
      }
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
