// The SIMD diffuse kernel's shading of eight hits (diffuse_kernel.h says which hits qualify and
// what the kernel computes): the surface interaction, emission with MIS, next-event estimation
// with MIS and cosine-weighted BSDF sampling with Russian roulette, lane-parallel. The driver
// (diffuse_kernel.cpp) gathers each lane from a PathBatch and scatters the results back.
//
// Every function is forced inline (core/simd.h): each driver's ISA clones get their own copies.
#pragma once

#include <algorithm>
#include <cstdint>

#include "core/sampler.h"
#include "core/simd.h"
#include "integrators/render_scene.h"
#include "integrators/simd_lanes.h"
#include "lights/environment_lanes.h"

namespace illum::diffuse {

using namespace simd;
using namespace lanes;

inline constexpr int kRouletteStart = 4;  // as the general path (path_tracer.cpp)

// Environment::sampleMany's samples as lanes: for sampleLightLanes, drawn ahead for a whole
// bucket so that the map searches' cache misses overlap.
struct EnvironmentLanes {
  vf direction[3], radiance[3], pdf;
  vi ok;
};

// Lanes [0, count) from samples[slot[k]] (a failed sample where slot[k] < 0); the lanes past
// count repeat the last.
ILLUM_SIMD_INLINE EnvironmentLanes environmentLanes(const EnvironmentSample* samples,
                                                    const int32_t* slot, int count) {
  EnvironmentLanes e;
  const EnvironmentSample none;
  for (int k = 0; k < kWidth; ++k) {
    const int32_t s = slot[std::min(k, count - 1)];
    const EnvironmentSample& x = s >= 0 ? samples[s] : none;
    for (int c = 0; c < 3; ++c)
      e.direction[c][k] = x.direction[c], e.radiance[c][k] = x.radiance[c];
    e.pdf[k] = x.pdf;
    e.ok[k] = x.ok ? -1 : 0;
  }
  return e;
}

// Eight hits to shade, one per lane. Inactive lanes hold ordinary values (the driver repeats an
// active lane into them), never garbage or denormals; their results are ignored.
struct HitLanes {
  vi active;
  V3 p0, p1, p2;  // the hit triangle
  vf b1, b2;      // the hit's barycentrics of p1 and p2
  V3 ns;          // the interpolated vertex normal, where hasN
  vi hasN;
  V3 kd, ke;                // the material's
  vi emissive, lightIndex;  // whether it emits; the triangle's light (-1: none)
  // Its GGX lobe (KernelMaterial), where gloss; else ks 0, pickDiffuse 1, pickGloss 0.
  V3 ks;
  vf alpha, pickDiffuse, pickGloss;
  vi gloss;
  // The path: its ray, throughput, radiance so far, segment (camera ray = 1), the MIS state of
  // its last scattering vertex and its sampler.
  V3 dir, beta, L, prevP;
  vi segment, prevDelta;
  vf prevPdf;
  vu seed, sampleIndex;
  // Drawn ahead for the whole bucket (the driver's environment stage), or null: the bounce's
  // first dimension group and the environment map's samples for its (u1, u2).
  const vf* drawnGroup = nullptr;
  const EnvironmentLanes* drawnEnvironment = nullptr;
};

// What shading the hits gives.
struct ShadeLanes {
  V3 p;  // the hit point
  V3 L;  // the radiance with this vertex's emission
  // The light sample's shadow ray (where `shadow`) and the radiance it carries if unblocked.
  vi shadow;
  V3 shadowO, shadowD, contribution;
  vf shadowMax;
  // The next segment (where `goOn`): its ray, throughput and BSDF pdf.
  vi goOn;
  V3 nextO, nextD, betaNext;
  vf pdf;
};

// Lane k's lobes.
ILLUM_SIMD_INLINE void setLobes(HitLanes& h, int k, const KernelMaterial& lobes) {
  setLane(h.kd, k, lobes.kd);
  setLane(h.ks, k, lobes.ks);
  h.alpha[k] = lobes.alpha;
  h.pickDiffuse[k] = lobes.pickDiffuse;
  h.pickGloss[k] = lobes.pickGloss;
  h.gloss[k] = lobes.gloss ? -1 : 0;
}

// Lane k's material, light and shading normal for a hit on `triangle` at barycentrics (b1,
// b2), which the lanes already hold.
ILLUM_SIMD_INLINE void gatherSurface(const RenderScene& scene, HitLanes& h, int k,
                                     uint32_t triangle) {
  const TriangleMesh& mesh = *scene.mesh;
  const uint32_t material = mesh.materialIds[triangle];
  const MaterialParams& m = scene.materials[material];
  setLobes(h, k, scene.kernelMaterials[material]);
  setLane(h.ke, k, m.ke);
  h.emissive[k] = m.emissive() ? -1 : 0;
  h.lightIndex[k] = scene.lights.meshTriangleLight(triangle);
  h.hasN[k] = 0;
  if (mesh.normals.empty()) return;
  const int32_t* n = &mesh.normalIndices[3 * size_t(triangle)];
  if (n[0] < 0 || n[1] < 0 || n[2] < 0) return;
  const float b1 = h.b1[k], b2 = h.b2[k], b0 = 1 - b1 - b2;
  const Vec3f sn =
      illum::normalize(mesh.normals[size_t(n[0])] * b0 + mesh.normals[size_t(n[1])] * b1 +
                       mesh.normals[size_t(n[2])] * b2);
  if (lengthSquared(sn) > 0) {
    setLane(h.ns, k, sn);
    h.hasN[k] = -1;
  }
}

// Lane k's hit-side values: the triangle, the normal and the material of `triangle` at
// barycentrics (b1, b2).
ILLUM_SIMD_INLINE void gatherHit(const RenderScene& scene, HitLanes& h, int k, uint32_t triangle,
                                 float b1, float b2) {
  const TriangleMesh& mesh = *scene.mesh;
  const uint32_t* index = &mesh.indices[3 * size_t(triangle)];
  setLane(h.p0, k, mesh.positions[index[0]]);
  setLane(h.p1, k, mesh.positions[index[1]]);
  setLane(h.p2, k, mesh.positions[index[2]]);
  h.b1[k] = b1;
  h.b2[k] = b2;
  gatherSurface(scene, h, k, triangle);
}

// A scene's lights as lanes, when it has at most eight (lane i: the light distribution's bin
// i), so that eight paths select their lights' values with one permute per value instead of
// loading them lane by lane. Each bin holds the light findBin would give it (never an empty
// bin: Distribution1D::findBin) and that light's values as the kernel reads them.
struct LightLanes {
  bool use = false;
  vf cdf, pmf, area;
  vi kind, twoSided;
  V3 Le, P, D, E2, N;  // radiance; p0 or position; e1 or direction; e2; normal
};

// Lane k of `t`: the values the kernel reads of the light findBin gives bin `bin` (never an
// empty bin: Distribution1D::findBin), its weight still to be divided by the total.
ILLUM_SIMD_INLINE void setLightLane(LightLanes& t, int k, const LightSet& lights, int bin) {
  const std::vector<float>& weights = lights.distribution().weights();
  int i = std::min(bin, int(lights.size()) - 1);
  while (i > 0 && weights[size_t(i)] == 0) --i;
  const Light& l = lights.light(size_t(i));
  t.pmf[k] = weights[size_t(i)];
  t.kind[k] = int32_t(l.kind);
  t.twoSided[k] = l.twoSided ? -1 : 0;
  setLane(t.Le, k,
          l.kind == LightKind::Environment ? lights.environment().uniformRadiance() : l.radiance);
  if (l.kind == LightKind::Triangle) {
    setLane(t.P, k, l.p0);
    setLane(t.D, k, l.e1);
    setLane(t.E2, k, l.e2);
    setLane(t.N, k, l.normal);
    t.area[k] = l.area;
  } else if (l.kind == LightKind::Point) {
    setLane(t.P, k, l.position);
  } else if (l.kind == LightKind::Directional) {
    setLane(t.D, k, l.direction);
  }
}

// Every value 0 (area 1): what lanes of kinds that have no such value hold.
ILLUM_SIMD_INLINE LightLanes emptyLightLanes() {
  LightLanes t;
  t.cdf = t.pmf = splat(0.0f);
  t.area = splat(1.0f);
  t.kind = t.twoSided = splati(0);
  t.Le = t.P = t.D = t.E2 = t.N = zero3();
  return t;
}

ILLUM_SIMD_INLINE LightLanes lightLanes(const LightSet& lights) {
  const int count = int(lights.size());
  if (count == 0 || count > kWidth) return LightLanes{};
  LightLanes t = emptyLightLanes();
  t.use = true;
  for (int bin = 0; bin < kWidth; ++bin) {
    if (bin < count) t.cdf[bin] = lights.distribution().cdf()[size_t(bin)];
    setLightLane(t, bin, lights, bin);
  }
  return t;
}

// table[index[k]] in each lane k (index in [0, 8)).
template <typename V>
ILLUM_SIMD_INLINE V pick(V table, vi index) {
#if defined(__clang__)
  V r;
  for (int k = 0; k < kWidth; ++k) r[k] = table[index[k] & (kWidth - 1)];
  return r;
#else
  return __builtin_shuffle(table, index);  // vpermps on AVX2
#endif
}
ILLUM_SIMD_INLINE V3 pick(const V3& table, vi index) {
  return {pick(table.x, index), pick(table.y, index), pick(table.z, index)};
}

// Concentric disk mapping and the cosine-weighted hemisphere (core/warp.h), lane-parallel.
ILLUM_SIMD_INLINE V3 cosineHemisphere(vf u0, vf u1) {
  const vf a = 2.0f * u0 - 1.0f, b = 2.0f * u1 - 1.0f;
  const vi aWins = abs(a) > abs(b);
  const vf r = simd::select(aWins, a, b);
  const vf safeA = simd::select(a == 0.0f, splat(1.0f), a);
  const vf safeB = simd::select(b == 0.0f, splat(1.0f), b);
  const vf phi = simd::select(aWins, (3.14159265358979324f / 4) * (b / safeA),
                              3.14159265358979324f / 2 - (3.14159265358979324f / 4) * (a / safeB));
  vf s, c;
  sincos(phi, &s, &c);
  const vi origin = (a == 0.0f) & (b == 0.0f);
  const vf dx = simd::select(origin, splat(0.0f), r * c);
  const vf dy = simd::select(origin, splat(0.0f), r * s);
  return {dx, dy, safeSqrt(1.0f - dx * dx - dy * dy)};
}

// Duff et al.'s orthonormal basis around n, to world space.
ILLUM_SIMD_INLINE V3 toWorld(const V3& n, const V3& local) {
  const vf sign = simd::select(n.z < 0.0f, splat(-1.0f), splat(1.0f));
  const vf a = -1.0f / (sign + n.z);
  const vf b = n.x * n.y * a;
  const V3 s{1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
  const V3 t{b, sign + n.y * n.y * a, -n.y};
  return s * local.x + t * local.y + n * local.z;
}

// Frame(n) (core/math.h), lane-parallel: the basis toWorld() uses, to and from local
// coordinates.
struct FrameLanes {
  V3 s, t, n;
};
ILLUM_SIMD_INLINE FrameLanes frameOf(const V3& n) {
  const vf sign = simd::select(n.z < 0.0f, splat(-1.0f), splat(1.0f));
  const vf a = -1.0f / (sign + n.z);
  const vf b = n.x * n.y * a;
  return {{1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x}, {b, sign + n.y * n.y * a, -n.y}, n};
}
ILLUM_SIMD_INLINE V3 toLocal(const FrameLanes& f, const V3& w) {
  return {dot(w, f.s), dot(w, f.t), dot(w, f.n)};
}
ILLUM_SIMD_INLINE V3 toWorld(const FrameLanes& f, const V3& l) {
  return f.s * l.x + f.t * l.y + f.n * l.z;
}

// The GGX lobe (shaders/common/microfacet.h, lobes/microfacet_reflection.h with no Fresnel
// factor and unit weight), lane-parallel, in the local frame: f cos and the pdf of sampling wi,
// zero where wo or wi is below the surface or their half vector is degenerate or below it.
ILLUM_SIMD_INLINE vf ggxLambda(vf cosTheta, vf alpha) {
  const vf c2 = cosTheta * cosTheta;
  const vf tan2 = max(1.0f - c2, splat(0.0f)) / c2;
  return 0.5f * (-1.0f + sqrt(1.0f + alpha * alpha * tan2));
}
ILLUM_SIMD_INLINE void ggxEval(const V3& wo, const V3& wi, vf alpha, vf* fCos, vf* pdf) {
  const V3 half = wo + wi;
  const vf len2 = dot(half, half);
  const V3 wm = half * (1.0f / sqrt(len2));
  const vf a2 = alpha * alpha, c2 = wm.z * wm.z;
  const vf d = c2 * (a2 - 1.0f) + 1.0f;
  const vf D = a2 / (3.14159265358979324f * d * d);
  const vf lo = ggxLambda(wo.z, alpha), li = ggxLambda(wi.z, alpha);
  const vi ok = (wo.z > 0.0f) & (wi.z > 0.0f) & (len2 > 0.0f) & (wm.z > 0.0f);
  *fCos = simd::select(ok, D * (1.0f / (1.0f + lo + li)) / (4.0f * wo.z), splat(0.0f));
  const vf cosOM = dot(wo, wm);
  const vf visible = (1.0f / (1.0f + lo)) * cosOM * D / wo.z;
  *pdf = simd::select(ok & (cosOM > 0.0f), visible / (4.0f * cosOM), splat(0.0f));
}
// ggx::sampleVisibleNormal (Dupuy and Benyoub 2023), lane-parallel.
ILLUM_SIMD_INLINE V3 ggxSampleNormal(const V3& wo, vf alpha, vf u0, vf u1) {
  const V3 woStd = normalize(V3{wo.x * alpha, wo.y * alpha, wo.z});
  vf sinPhi, cosPhi;
  sincos(2.0f * 3.14159265358979324f * u0, &sinPhi, &cosPhi);
  const vf z = (1.0f - u1) * (1.0f + woStd.z) - woStd.z;
  const vf sinTheta = safeSqrt(1.0f - z * z);
  const V3 h{sinTheta * cosPhi + woStd.x, sinTheta * sinPhi + woStd.y, z + woStd.z};
  return normalize(V3{h.x * alpha, h.y * alpha, max(h.z, splat(0.0f))});
}

ILLUM_SIMD_INLINE vf powerHeuristic(vf a, vf b) {
  const vf a2 = a * a, b2 = b * b;
  return simd::select(a2 + b2 > 0.0f, a2 / (a2 + b2), splat(0.0f));
}

// offsetRayOrigin() (accel/ray_scene.cpp) lane-parallel: a few ULPs along n, or a fixed step
// near the origin.
ILLUM_SIMD_INLINE V3 offsetOrigin(const V3& p, const V3& n) {
  constexpr float kOrigin = 1.0f / 32.0f, kFloatScale = 1.0f / 65536.0f, kIntScale = 256.0f;
  auto one = [&](vf pc, vf nc) __attribute__((always_inline)) {
    const vi offset = __builtin_convertvector(kIntScale * nc, vi);
    const vi bits = (vi)pc;
    const vf moved = (vf)(bits + simd::select(pc < 0.0f, -offset, offset));
    return simd::select(abs(pc) < kOrigin, pc + kFloatScale * nc, moved);
  };
  return {one(p.x, n.x), one(p.y, n.y), one(p.z, n.z)};
}

// One light sample per active lane at p: LightSet::sample's choice and sampleLight's values
// for the light kinds the kernels take (chooseKernelMaterials), with the same arithmetic, so
// the same bits; the uniform environment's direction excepted (its sincos is the lanes').
struct LightSampleLanes {
  V3 wi, Li;
  vf pdf;    // the choice's probability times the light's density (delta lights: the choice's)
  vi ok;     // a sample with pdf > 0 (Li may still be black)
  vi delta;  // point or directional
  // What the shadow ray needs: the chosen light's kind, the triangle's point and normal, the
  // point light's position, the cosine at the light (abs).
  vi isTri, isPoint, isEnv;
  V3 q, lightP, lightN;
  vf cosL;
};

// `ahead`: the map's samples for (uLightX, uLightY), drawn ahead, or null to draw them here.
ILLUM_SIMD_INLINE LightSampleLanes sampleLightLanes(const LightSet& lights, const LightLanes& lt,
                                                    const V3& p, vi active, vf uLight, vf uLightX,
                                                    vf uLightY,
                                                    const EnvironmentLanes* ahead = nullptr) {
  const std::vector<float>& cdf = lights.distribution().cdf();
  const float lightTotal = lights.distribution().total();
  const int lightCount = int(lights.size());
  // Light choice: the first bin with cdf[i + 1] > u (binary search on all lanes), never an
  // empty bin (Distribution1D::findBin).
  vi lo = splati(0), hi = splati(lightCount);  // answer in [lo, hi)
  for (int span = lightCount; span > 1; span = (span + 1) / 2) {
    const vi mid = (lo + hi) >> 1;
    vf cdfMid;
    if (lt.use)
      cdfMid = pick(lt.cdf, mid);  // (mid < lightCount)
    else
      for (int k = 0; k < kWidth; ++k) cdfMid[k] = cdf[size_t(std::max(0, mid[k]))];
    const vi right = cdfMid <= uLight;  // cdf[mid] <= u: the bin is at mid or after
    lo = simd::select(right & (mid > lo), mid, lo);
    hi = simd::select(right, hi, mid);
    if (!anyTrue(hi - lo > 1)) break;
  }
  // Next-event estimation, light by light kind; gathered per lane, evaluated lane-parallel.
  // The chosen lights' values: one permute each from the table, or lane by lane.
  LightLanes chosen = emptyLightLanes();
  if (lt.use) {
    const vi bin = simd::select(lo < lightCount - 1, lo, splati(lightCount - 1));
    chosen.pmf = pick(lt.pmf, bin);
    chosen.kind = pick(lt.kind, bin);
    chosen.twoSided = pick(lt.twoSided, bin);
    chosen.Le = pick(lt.Le, bin);
    chosen.P = pick(lt.P, bin);
    chosen.D = pick(lt.D, bin);
    chosen.E2 = pick(lt.E2, bin);
    chosen.N = pick(lt.N, bin);
    chosen.area = pick(lt.area, bin);
  } else if (lightCount > 0) {
    for (int k = 0; k < kWidth; ++k) setLightLane(chosen, k, lights, lo[k]);
  }
  vf pmf = chosen.pmf, lightArea = chosen.area;
  const vi kind = chosen.kind, twoSided = chosen.twoSided;
  const V3 &Le = chosen.Le, &lightP = chosen.P, &lightDir = chosen.D, &e2 = chosen.E2,
           &lightN = chosen.N;
  // Distribution1D::probability, lane-parallel.
  pmf = lightTotal > 0 ? pmf / lightTotal : splat(0.0f);

  const vi isTri = kind == int32_t(LightKind::Triangle);
  const vi isPoint = kind == int32_t(LightKind::Point);
  const vi isDir = kind == int32_t(LightKind::Directional);
  const vi isEnv = kind == int32_t(LightKind::Environment);
  // Triangle: uniform barycentrics; point: the position; directional/environment: a
  // direction (uniform sphere for a uniform environment, the map's importance sampling for a
  // map).
  const vf su = sqrt(uLightX);
  const V3 q = lightP + lightDir * (1.0f - su) + e2 * (uLightY * su);
  const V3 target = select(isTri, q, lightP);
  const V3 d = target - p;
  const vf dist2 = dot(d, d);
  const vf dist = sqrt(dist2);
  V3 wi = d * (1.0f / dist);
  wi = select(isDir, -lightDir, wi);
  vf envPdf = splat(kInv4Pi);
  V3 envL = Le;
  vi envOk = splati(-1);
  if (anyTrue(isEnv & active) && !lights.environment().isUniform()) {
    // A map: Environment::sample's directions, radiances and densities, lane-parallel.
    vf envDir[3], envRadiance[3];
    if (ahead) {
      for (int c = 0; c < 3; ++c)
        envDir[c] = ahead->direction[c], envRadiance[c] = ahead->radiance[c];
      envPdf = ahead->pdf;
      envOk = ahead->ok;
    } else {
      sampleEnvironmentLanes(lights.environment().mapTables(), uLightX, uLightY, envDir,
                             envRadiance, &envPdf, &envOk);
    }
    envL = {envRadiance[0], envRadiance[1], envRadiance[2]};
    envOk &= envPdf > 0.0f;
    wi = select(isEnv, V3{envDir[0], envDir[1], envDir[2]}, wi);
  } else if (anyTrue(isEnv)) {  // (the sincos only where a lane chose the environment)
    vf envS, envC;
    sincos(2.0f * 3.14159265358979324f * uLightY, &envS, &envC);
    const vf ez = 1.0f - 2.0f * uLightX;
    const vf er = safeSqrt(1.0f - ez * ez);
    const V3 envDir{er * envC, er * envS, ez};
    wi = select(isEnv, envDir, wi);
  }
  vf cosL = -dot(lightN, wi);
  vi lightOk = active & (lightCount > 0 ? pmf > 0.0f : splati(0));
  lightOk &= ~(isTri | isPoint) | (dist2 > 0.0f);
  lightOk &= ~isTri | (cosL > 0.0f) | twoSided;
  cosL = abs(cosL);
  lightOk &= ~isTri | (cosL > 0.0f);
  lightOk &= ~isEnv | envOk;
  const vf lightPdf =
      simd::select(isTri, pmf * dist2 / (cosL * lightArea), simd::select(isEnv, pmf * envPdf, pmf));
  LightSampleLanes out;
  out.Li = select(isPoint, Le * (1.0f / dist2), select(isEnv, envL, Le));
  out.delta = isPoint | isDir;
  lightOk &= lightPdf > 0.0f;
  out.wi = wi;
  out.pdf = lightPdf;
  out.ok = lightOk;
  out.isTri = isTri, out.isPoint = isPoint, out.isEnv = isEnv;
  out.q = q, out.lightP = lightP, out.lightN = lightN;
  out.cosL = cosL;
  return out;
}

// The shadow ray of light sample `ls` from p (geometric normal ng): shadowRayTo()
// (path_tracer.cpp) lane-parallel, off the surface on the light's side to just off the light.
struct ShadowRayLanes {
  V3 o, d;
  vf tMax;
  vi nonEmpty;  // false where the (offset) light point is the origin itself
};
ILLUM_SIMD_INLINE ShadowRayLanes shadowRayLanes(const LightSampleLanes& ls, const V3& p,
                                                const V3& ng) {
  ShadowRayLanes r;
  const V3& wi = ls.wi;
  r.o = offsetOrigin(p, select(dot(wi, ng) > 0.0f, ng, -ng));
  const V3 lightOffsetN =
      select(ls.cosL > 0.0f, select(dot(ls.lightN, wi) < 0.0f, ls.lightN, -ls.lightN), ls.lightN);
  const V3 targetOff = select(ls.isTri, offsetOrigin(ls.q, lightOffsetN), ls.lightP);
  const V3 toTarget = targetOff - r.o;
  const vf targetDist = sqrt(dot(toTarget, toTarget));
  const vi finite = ls.isTri | ls.isPoint;
  r.d = select(finite, toTarget * (1.0f / targetDist), wi);
  r.tMax = simd::select(finite, targetDist * (1 - 1e-4f), splat(INFINITY));
  r.nonEmpty = ~finite | (targetDist > 0.0f);
  return r;
}

// --clamp-indirect on lanes: a contribution carried by a path of `segments` segments, scaled
// down to `limit` (maximum component) when the light bounced at least twice; limit 0 leaves it
// unchanged. The same arithmetic as clampIndirect() in path_tracer.cpp.
ILLUM_SIMD_INLINE V3 clampIndirectLanes(const V3& c, vi segments, float limit) {
  if (limit <= 0) return c;
  const vf m = max(c.x, max(c.y, c.z));
  return select((segments >= 3) & (m > limit), c * (limit / m), c);
}

// Shades the active lanes of `h` (segment <= maxDepth; emission is added at every hit, the
// light sample and the next direction only below maxDepth). clampIndirect: --clamp-indirect's
// limit, 0 for none.
// kAvx2: the AVX2 clone's version (AVX2 gathers).
template <bool kAvx2>
ILLUM_SIMD_INLINE void shadeHits(const RenderScene& scene, const LightLanes& lt, const HitLanes& h,
                                 int maxDepth, float clampIndirect, ShadeLanes& out) {
  const LightSet& lights = scene.lights;
  vi active = h.active;

  // The surface interaction (surfaceAt in path_tracer.cpp).
  const vf b1 = h.b1, b2 = h.b2, b0 = 1.0f - b1 - b2;
  const V3 p = h.p0 * b0 + h.p1 * b1 + h.p2 * b2;
  V3 ng = normalize(cross(h.p1 - h.p0, h.p2 - h.p0));
  V3 ns = select(h.hasN, h.ns, ng);
  const V3 wo = -h.dir;
  const vi front = dot(ng, wo) > 0.0f;
  ng = select(front, ng, -ng);
  ns = select(front, ns, -ns);
  ns = select(dot(ns, ng) <= 0.0f, ng, ns);
  if (anyTrue(h.hasN)) {
    // validShadingNormal() for interpolated normals, as surfaceAt(): the test lane-parallel
    // with the same arithmetic, the rare bend lane by lane with the scalar code.
    const vf woNg = dot(wo, ng);
    const vf margin = min(0.9f * woNg, splat(0.01f));
    const vi bend = h.hasN & (2.0f * dot(ns, wo) * dot(ns, ng) - woNg < margin);
    if (anyTrue(bend))
      for (int k = 0; k < kWidth; ++k)
        if (bend[k]) setLane(ns, k, validShadingNormal(lane(ng, k), lane(wo, k), lane(ns, k)));
  }
  out.p = p;

  // Emission: one-sided, MIS against the light sample of the previous vertex.
  V3 L = h.L;
  const vi emits = h.emissive & front;
  if (anyTrue(emits & active)) {
    vf w = splat(1.0f);
    for (int k = 0; k < kWidth; ++k) {
      if (!active[k] || !emits[k] || h.prevDelta[k] || h.lightIndex[k] < 0) continue;
      w[k] = illum::powerHeuristic(
          h.prevPdf[k], lights.pdfArea(h.lightIndex[k], lane(h.prevP, k), lane(p, k), lane(ng, k)));
    }
    const V3 add = clampIndirectLanes(h.beta * h.ke * w, h.segment, clampIndirect);
    L = select(emits, L + add, L);
  }
  out.L = L;
  active &= h.segment < maxDepth;

  // Sample dimensions of this bounce: camera dims 8, 12 per bounce, two groups of four.
  const vu group = vu(2u + 3u * (vu)(h.segment - 1));
  // g0[3] is the lobe choice, computed only where a lane has two lobes; g1[3] is unused.
  const bool anyGloss = anyTrue(h.gloss & active);
  vf g0[4], g1[4];
  if (h.drawnGroup)
    for (int c = 0; c < 4; ++c) g0[c] = h.drawnGroup[c];
  else
    sampleGroup<kAvx2>(h.seed, h.sampleIndex, group, anyGloss ? 4 : 3, g0);
  sampleGroup<kAvx2>(h.seed, h.sampleIndex, group + 1u, 3, g1);
  const vf uLight = g0[0], uLightX = g0[1], uLightY = g0[2];
  const vf uDirX = g1[0], uDirY = g1[1], uRoulette = g1[2];
  // The shading frame and wo in it, for the GGX lobe.
  FrameLanes frame{ns, ns, ns};  // (only the GGX lobe needs it)
  if (anyGloss) frame = frameOf(ns);
  const V3 woLocal = anyGloss ? toLocal(frame, wo) : zero3();

  // The light sample (next-event estimation).
  const LightSampleLanes ls =
      sampleLightLanes(lights, lt, p, active, uLight, uLightX, uLightY, h.drawnEnvironment);
  const V3& wi = ls.wi;
  const V3& Li = ls.Li;
  const vf lightPdf = ls.pdf;
  const vi delta = ls.delta;
  vi lightOk = ls.ok;
  // The Lambert lobe towards wi (Bsdf::evalAll): both sides above the geometric normal.
  const V3& kd = h.kd;
  const vf cosI = dot(ns, wi), cosO = dot(ns, wo);
  const vi lobeSees = (dot(wi, ng) > 0.0f) & (cosI > 0.0f) & (cosO > 0.0f);
  vf lobePdf = cosI * kInvPi;
  V3 f = kd * simd::select(lobeSees, cosI * kInvPi, splat(0.0f));
  if (anyGloss) {
    // Bsdf::evalAll of Lambert and GGX: the sum of their f cos, and of their pdfs weighted by
    // their selection probabilities (Lambert-only lanes keep the values above).
    vf gf, gp;
    ggxEval(woLocal, toLocal(frame, wi), h.alpha, &gf, &gp);
    f = select(h.gloss, f + h.ks * gf, f);
    lobePdf = simd::select(h.gloss, h.pickDiffuse * lobePdf + h.pickGloss * gp, lobePdf);
  }
  lightOk &= lobeSees & ((kd.x > 0.0f) | (kd.y > 0.0f) | (kd.z > 0.0f));
  const vf misW = simd::select(delta, splat(1.0f), powerHeuristic(lightPdf, lobePdf));
  out.contribution =
      clampIndirectLanes(h.beta * f * Li * (misW / lightPdf), h.segment + 1, clampIndirect);
  const ShadowRayLanes shadowRay = shadowRayLanes(ls, p, ng);
  out.shadowO = shadowRay.o;
  out.shadowD = shadowRay.d;
  out.shadowMax = shadowRay.tMax;
  lightOk &= shadowRay.nonEmpty;
  out.shadow = lightOk;

  // BSDF sample: cosine-weighted about ns; reflection only (above ng).
  const V3 local = cosineHemisphere(uDirX, uDirY);
  out.nextD = toWorld(ns, local);
  out.pdf = local.z * kInvPi;
  vi goOn = active & (cosO > 0.0f) & (out.pdf > 0.0f) & (dot(out.nextD, ng) > 0.0f);
  // f cos / pdf of the Lambert lobe is Kd.
  V3 betaNext = h.beta * kd;
  if (anyGloss) {
    // Bsdf::sample with two lobes: the lobe chosen by uLobe samples a direction (the GGX lobe
    // its visible normals, reflected), then f cos / pdf of both lobes together.
    const vi chooseGloss = h.gloss & ~(g0[3] < h.pickDiffuse);
    const V3 wm = ggxSampleNormal(woLocal, h.alpha, uDirX, uDirY);
    const V3 wiGloss = wm * (2.0f * dot(woLocal, wm)) - woLocal;
    vf ownF, ownPdf;
    ggxEval(woLocal, wiGloss, h.alpha, &ownF, &ownPdf);
    const vi glossOk = (woLocal.z > 0.0f) & (wiGloss.z > 0.0f) & (ownPdf > 0.0f);
    const V3 dir = select(chooseGloss, toWorld(frame, wiGloss), out.nextD);
    const V3 wi = toLocal(frame, dir);
    const vi sees = (woLocal.z > 0.0f) & (wi.z > 0.0f);
    const vf lambert = simd::select(sees, wi.z * kInvPi, splat(0.0f));
    vf gf, gp;
    ggxEval(woLocal, wi, h.alpha, &gf, &gp);
    const V3 fSum = kd * lambert + h.ks * gf;
    const vf pdf = h.pickDiffuse * lambert + h.pickGloss * gp;
    const V3 beta = h.beta * (fSum * (1.0f / pdf));
    const vi finite =
        (abs(beta.x) < INFINITY) & (abs(beta.y) < INFINITY) & (abs(beta.z) < INFINITY);
    const vi sampled = simd::select(chooseGloss, glossOk, (cosO > 0.0f) & (out.pdf > 0.0f));
    const vi glossGoOn =
        active & sampled & (dot(wo, ng) > 0.0f) & (dot(dir, ng) > 0.0f) & (pdf > 0.0f) & finite;
    out.nextD = select(h.gloss, dir, out.nextD);
    out.pdf = simd::select(h.gloss, pdf, out.pdf);
    betaNext = select(h.gloss, beta, betaNext);
    goOn = simd::select(h.gloss, glossGoOn, goOn);
  }
  const vf maxBeta = max(betaNext.x, max(betaNext.y, betaNext.z));
  goOn &= maxBeta > 0.0f;
  const vi roulette = h.segment >= kRouletteStart;
  const vf survive = min(splat(1.0f), maxBeta);
  goOn &= ~roulette | (uRoulette < survive);
  out.betaNext = select(roulette, betaNext * (1.0f / survive), betaNext);
  out.goOn = goOn;
  out.nextO = offsetOrigin(p, ng);
}

}  // namespace illum::diffuse
