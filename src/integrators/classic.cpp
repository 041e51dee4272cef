#include "integrators/classic.h"

#include <cmath>

#include "common/fresnel.h"
#include "core/sampler.h"
#include "integrators/path_tracer.h"
#include "lobes/smooth_dielectric.h"

namespace illum {

namespace {

// Recursion stops here whatever max_depth says: reflection and refraction branch at every
// glass hit (2^depth rays).
constexpr int kMaxClassicDepth = 8;
// Rays whose contribution to the pixel would be below this are not traced.
constexpr float kMinWeight = 1e-4f;
constexpr int kMaxPassThroughs = 64;

struct Tracer {
  const RenderScene& scene;
  TextureThread* texThread;
  PathSampler& sampler;
  uint32_t draws = 0;  // counter for the hashed light-position samples

  Vec3f background(const Vec3f& dir) const {
    const Environment& env = scene.lights.environment();
    return env.active() ? env.radiance(dir) : Vec3f(0.0f);
  }

  // The reflection-map-or-environment radiance in direction dir (Ir without ray tracing).
  Vec3f mapped(const MaterialParams& m, const Vec3f& dir) const {
    if (m.reflectionMap >= 0 && scene.textures) {
      bool covered = true;  // `refl -clamp on` may leave dir uncovered: the background
      const Vec3f L = scene.textures->reflectionRadiance(texThread, m.reflectionMap, dir, &covered);
      if (covered) return L;
    }
    return background(dir);
  }

  // What a traced reflection/refraction ray sees: scene geometry, else the material's `refl`
  // (escaping rays see the map instead of the environment, as in the physical policy).
  Vec3f traced(const MaterialParams& from, const Vec3f& o, const Vec3f& dir, int depth,
               float weight, bool* hitSomething = nullptr) {
    bool hit = false;
    Vec3f c = radiance(o, dir, depth, weight, &hit, from.reflectionMap);
    if (hitSomething) *hitSomething = hit;
    return c;
  }

  // Radiance along the ray (o, dir). *hit: whether it met a surface (for alpha).
  // `escapeMap`: the refl map escaping rays see (-1: the environment).
  Vec3f radiance(Vec3f o, const Vec3f& dir, int depth, float weight, bool* hit,
                 int escapeMap = -1) {
    *hit = false;
    for (int pass = 0; pass < kMaxPassThroughs; ++pass) {
      RayHit h;
      if (!scene.rays.intersect(o, dir, INFINITY, h)) {
        if (escapeMap >= 0 && scene.textures) {
          bool covered = true;
          const Vec3f L = scene.textures->reflectionRadiance(texThread, escapeMap, dir, &covered);
          if (covered) return L;
        }
        return background(dir);
      }
      if (h.geometry == scene.quadLightGeometry || h.geometry == scene.sphereLightGeometry) {
        *hit = true;
        const bool quad = h.geometry == scene.quadLightGeometry;
        const LightSet& lights = scene.lights;
        const int index =
            quad ? lights.quadTriangleLight(h.primitive) : lights.sphereLight(h.primitive);
        if (index < 0) return Vec3f(0.0f);
        const Vec3f p = o + dir * h.t;
        const Light& l = lights.light(size_t(index));
        return lights.emitted(index, quad ? l.normal : normalize(p - l.position), -dir);
      }
      SurfaceInteraction s = surfaceAt(*scene.mesh, h, -dir);
      MaterialParams mappedParams;
      const MaterialParams& m = materialAt(scene, texThread, s, dir, 0.0f, nullptr, mappedParams);
      if (m.matte) {  // invisible to every ray
        o = offsetRayOrigin(s.p, -s.ng);
        continue;
      }
      *hit = true;
      return shade(m, s, dir, depth, weight);
    }
    return Vec3f(0.0f);
  }

  Vec3f shade(const MaterialParams& m, const SurfaceInteraction& s, const Vec3f& dir, int depth,
              float weight) {
    const Vec3f N = s.ns, V = -dir;
    const float cosNV = std::max(0.0f, dot(N, V));
    const Vec3f kd = m.kd * s.kdScale;
    Vec3f colour = m.emissive() && s.front ? m.ke : Vec3f(0.0f);
    const int model = m.model;
    const bool secondary = depth > 1;

    if (model == 0) {
      colour += kd;
    } else {
      // The light sums D, S and S_F: one term per light (its intensity I_j as it arrives,
      // shadowed by opaque and dissolved surfaces).
      Vec3f D(0.0f), S(0.0f), SF(0.0f);
      const LightSet& lights = scene.lights;
      for (size_t j = 0; j < lights.size(); ++j) {
        if (lights.light(j).kind == LightKind::Environment) continue;
        const Vec2f u(sampler.hashed(draws, uint32_t(2 * j)),
                      sampler.hashed(draws, uint32_t(2 * j + 1)));
        LightSample ls;
        if (!lights.sampleLight(j, 1.0f, s.p, u, ls) || !(ls.pdf > 0) ||
            !mapLightSample(scene, texThread, ls))
          continue;
        const float nl = dot(N, ls.wi);
        if (nl <= 0) continue;  // a light behind the surface lights nothing of it
        const float T = lightSampleTransmittance(scene, texThread, s.p, s.ng, ls);
        if (T <= 0) continue;
        const Vec3f I = ls.Li * (T / ls.pdf);
        const Vec3f H = normalize(ls.wi + V);
        const float highlight = std::pow(std::max(0.0f, dot(N, H)), m.ns);
        D += I * nl;
        S += I * highlight;
        SF += fresnelSchlick(m.ks, std::max(0.0f, dot(ls.wi, H))) * I * highlight;
      }
      ++draws;
      colour += m.ka * scene.ambient + kd * D;
      if (model >= 2) {
        const bool fresnel = model == 5 || model == 7;
        Vec3f Ir(0.0f);
        if (model >= 3) {
          // Ir: ray traced for 3-7, the reflection map (else environment) only for 8, 9.
          const Vec3f R = reflect(V, N);
          const Vec3f frR = fresnel ? fresnelSchlick(m.ks, cosNV) : Vec3f(1.0f);
          const float w = weight * maxComponent(m.ks * frR);
          if (model == 8 || model == 9)
            Ir = mapped(m, R);
          else if (secondary && w > kMinWeight)
            Ir = traced(m, offsetRayOrigin(s.p, s.ng), R, depth - 1, w);
          Ir *= frR;
        }
        colour += m.ks * ((fresnel ? SF : S) + Ir);
        if (model == 6 || model == 7) {
          // It: the refracted ray, tinted by Tf at every refraction (as the equation is
          // evaluated at every hit); nothing under total internal reflection.
          const Vec3f share =
              model == 6 ? Vec3f(1.0f) - m.ks : Vec3f(1.0f) - fresnelSchlick(m.ks, cosNV);
          const float eta = s.front ? m.ni : 1 / m.ni;
          float cosT = 0;
          const float w = weight * maxComponent(share * m.tf);
          if (secondary && w > kMinWeight && fresnelDielectric(cosNV, eta, &cosT) < 1) {
            const Vec3f T = -V / eta + N * (cosNV / eta - cosT);
            colour +=
                share * m.tf * traced(m, offsetRayOrigin(s.p, -s.ng), normalize(T), depth - 1, w);
          }
        }
        if (model == 4 || model == 9) {
          // Model 4's dissolve boost (§2.3.3 item 4): highlights and reflections stay visible.
          const float boost = average(m.ks * (S + Ir));
          return blendDissolve(m, s, dir, colour, depth, weight,
                               std::max(m.dissolve(cosNV), boost));
        }
      }
    }
    return blendDissolve(m, s, dir, colour, depth, weight, m.dissolve(cosNV));
  }

  // d as written: colour d + (what lies behind) (1 - d).
  Vec3f blendDissolve(const MaterialParams&, const SurfaceInteraction& s, const Vec3f& dir,
                      const Vec3f& colour, int depth, float weight, float d) {
    d = clamp01(d);
    if (d >= 1) return colour;
    bool hit = false;
    const Vec3f behind = weight * (1 - d) > kMinWeight ? radiance(offsetRayOrigin(s.p, -s.ng), dir,
                                                                  depth, weight * (1 - d), &hit)
                                                       : Vec3f(0.0f);
    return colour * d + behind * (1 - d);
  }
};

}  // namespace

void traceClassic(const RenderScene& scene, PathBatch& b, int maxDepth, TextureThread* texThread) {
  const int depth = std::min(std::max(maxDepth, 1), kMaxClassicDepth);
  for (uint32_t i = 0; i < uint32_t(b.count); ++i) {
    PathSampler sampler(b.seed[i], b.sample[i]);
    Tracer tracer{scene, texThread, sampler};
    bool hit = false;
    const Vec3f L = tracer.radiance(b.origin(i), b.direction(i), depth, 1.0f, &hit);
    b.setRadiance(i, isFinite(L) ? L : Vec3f(0.0f));
    b.alpha[i] = hit ? 1.0f : 0.0f;
  }
}

}  // namespace illum
