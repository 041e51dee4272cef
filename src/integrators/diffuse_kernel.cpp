#include "integrators/diffuse_kernel.h"

#include <cstdlib>
#include <string_view>

#include "core/sampler.h"
#include "core/simd.h"
#include "integrators/simd_lanes.h"

namespace illum {

using namespace simd;
using namespace lanes;

namespace {

constexpr int kRouletteStart = 4;  // as the general path (path_tracer.cpp)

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

}  // namespace

std::vector<uint8_t> diffuseKernelMaterials(const RenderScene& scene) {
  std::vector<uint8_t> ok;
  if (scene.shadowsNeedTransmittance || !scene.mesh || !scene.mesh->vertexColors.empty()) return ok;
  const LightSet& lights = scene.lights;
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights.light(i);
    const bool supported = l.kind == LightKind::Triangle || l.kind == LightKind::Point ||
                           l.kind == LightKind::Directional ||
                           (l.kind == LightKind::Environment && lights.environment().isUniform());
    if (!supported) return ok;
  }
  ok.assign(scene.materials.size(), 0);
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const MaterialParams& p = scene.materials[m];
    // (The metal/rough model always has a specular layer: never the kernel's.)
    const bool lambertOnly =
        !p.pbr.enabled && (p.model == 1 || ((p.model == 2 || p.model == 3 || p.model == 8) &&
                                            maxComponent(p.ks) <= 0));
    const bool maps = scene.textures && scene.textures->maps(uint32_t(m)).any;
    // Kd in (0, 1]: one lobe, and the energy rule never scales it.
    const bool kdOk = maxComponent(p.kd) > 0 && maxComponent(p.kd) <= 1;
    ok[m] = lambertOnly && !maps && !p.hasCoverage() && !p.unlit && !p.matte && kdOk;
  }
  return ok;
}

// The kernel's body, compiled twice below: for AVX2 and for the baseline ISA.
ILLUM_SIMD_INLINE void shadeDiffuseBody(const RenderScene& scene, PathBatch& b, const uint32_t* ids,
                                        int n, int maxDepth, std::vector<uint32_t>& live) {
  const TriangleMesh& mesh = *scene.mesh;
  const LightSet& lights = scene.lights;
  const std::vector<float>& cdf = lights.distribution().cdf();
  const std::vector<float>& lightWeights = lights.distribution().weights();
  const float lightTotal = lights.distribution().total();
  const int lightCount = int(lights.size());
  const bool hasNormals = !mesh.normals.empty();

  for (int start = 0; start < n; start += kWidth) {
    const int count = std::min(kWidth, n - start);
    const uint32_t* lanes = ids + start;
    vi active = splati(0);
    for (int k = 0; k < count; ++k) active[k] = -1;

    // Gather: the hit, the path, the triangle. Lanes past `count` repeat the last path (their
    // results are dropped), so they hold ordinary values rather than garbage or denormals.
    V3 p0, p1, p2, dir, beta, L, kd, ke, prevP, ns = zero3();
    vf bu, bv, prevPdf;
    vi segment, prevDelta, emissive, lightIndex, hasN;
    vu seed, sampleIndex;
    for (int k = 0; k < kWidth; ++k) {
      const uint32_t i = lanes[std::min(k, count - 1)];
      hasN[k] = 0;
      const RayHit& hit = b.hits[i];
      const uint32_t t = hit.primitive;
      setLane(p0, k, mesh.positions[mesh.indices[3 * t]]);
      setLane(p1, k, mesh.positions[mesh.indices[3 * t + 1]]);
      setLane(p2, k, mesh.positions[mesh.indices[3 * t + 2]]);
      bu[k] = hit.u;
      bv[k] = hit.v;
      setLane(dir, k, b.direction(i));
      setLane(beta, k, b.beta(i));
      setLane(L, k, b.radiance(i));
      const MaterialParams& m = scene.materials[mesh.materialIds[t]];
      setLane(kd, k, m.kd);
      setLane(ke, k, m.ke);
      emissive[k] = m.emissive() ? -1 : 0;
      lightIndex[k] = lights.meshTriangleLight(t);
      segment[k] = b.segment[i];
      prevDelta[k] = b.prevDelta[i] ? -1 : 0;
      prevPdf[k] = b.prevPdfTraced[i];
      setLane(prevP, k, b.prevP(i));
      seed[k] = b.seed[i];
      sampleIndex[k] = b.sample[i];
      if (hasNormals) {
        const int32_t n0 = mesh.normalIndices[3 * t], n1 = mesh.normalIndices[3 * t + 1],
                      n2 = mesh.normalIndices[3 * t + 2];
        if (n0 >= 0 && n1 >= 0 && n2 >= 0) {
          const float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
          const Vec3f sn =
              illum::normalize(mesh.normals[size_t(n0)] * b0 + mesh.normals[size_t(n1)] * b1 +
                               mesh.normals[size_t(n2)] * b2);
          if (lengthSquared(sn) > 0) {
            setLane(ns, k, sn);
            hasN[k] = -1;
          }
        }
      }
    }

    // The surface interaction (surfaceAt in path_tracer.cpp).
    const vf b1 = bu, b2 = bv, b0 = 1.0f - b1 - b2;
    const V3 p = p0 * b0 + p1 * b1 + p2 * b2;
    V3 ng = normalize(cross(p1 - p0, p2 - p0));
    ns = select(hasN, ns, ng);
    const V3 wo = -dir;
    const vi front = dot(ng, wo) > 0.0f;
    ng = select(front, ng, -ng);
    ns = select(front, ns, -ns);
    ns = select(dot(ns, ng) <= 0.0f, ng, ns);

    // Camera-ray coverage; emission (one-sided, MIS against the light sample of the previous
    // vertex).
    for (int k = 0; k < count; ++k)
      if (segment[k] == 1) b.alpha[lanes[k]] = 1;
    const vi emits = emissive & front;
    if (anyTrue(emits & active)) {
      vf w = splat(1.0f);
      for (int k = 0; k < count; ++k) {
        if (!emits[k] || prevDelta[k] || lightIndex[k] < 0) continue;
        w[k] = illum::powerHeuristic(
            prevPdf[k], lights.pdfArea(lightIndex[k], lane(prevP, k), lane(p, k), lane(ng, k)));
      }
      const V3 add = beta * ke * w;
      L = select(emits, L + add, L);
    }
    active &= segment < maxDepth;

    // Sample dimensions of this bounce: camera dims 8, 12 per bounce, two groups of four.
    const vu group = vu(2u + 3u * (vu)(segment - 1));
    // g0[3] is the lobe choice and g1[3] unused: one lobe here, so neither is computed.
    vf g0[4], g1[4];
    sampleGroup(seed, sampleIndex, group, 3, g0);
    sampleGroup(seed, sampleIndex, group + 1u, 3, g1);
    const vf uLight = g0[0], uLightX = g0[1], uLightY = g0[2];
    const vf uDirX = g1[0], uDirY = g1[1], uRoulette = g1[2];

    // Light choice: the first bin with cdf[i + 1] > u (binary search on all lanes), never an
    // empty bin (Distribution1D::findBin).
    vi lo = splati(0), hi = splati(lightCount);  // answer in [lo, hi)
    for (int span = lightCount; span > 1; span = (span + 1) / 2) {
      const vi mid = (lo + hi) >> 1;
      vf cdfMid;
      for (int k = 0; k < kWidth; ++k) cdfMid[k] = cdf[size_t(std::max(0, mid[k]))];
      const vi right = cdfMid <= uLight;  // cdf[mid] <= u: the bin is at mid or after
      lo = simd::select(right & (mid > lo), mid, lo);
      hi = simd::select(right, hi, mid);
      if (!anyTrue(hi - lo > 1)) break;
    }
    // Next-event estimation, light by light kind; gathered per lane, evaluated lane-parallel.
    V3 lightP = zero3(), lightN = zero3(), Le = zero3(), lightDir = zero3();
    vf lightArea = splat(1.0f), pmf = splat(0.0f);
    vi kind = splati(0), twoSided = splati(0);
    for (int k = 0; k < kWidth; ++k) {
      int i = std::min(lo[k], lightCount - 1);
      while (i > 0 && lightWeights[size_t(i)] == 0) --i;
      lo[k] = i;
      if (lightCount == 0) continue;
      const Light& l = lights.light(size_t(i));
      pmf[k] = lightWeights[size_t(i)];  // divided by the total below, all lanes at once
      kind[k] = int32_t(l.kind);
      twoSided[k] = l.twoSided ? -1 : 0;
      setLane(
          Le, k,
          l.kind == LightKind::Environment ? lights.environment().uniformRadiance() : l.radiance);
      if (l.kind == LightKind::Triangle) {
        setLane(lightP, k, l.p0);
        setLane(lightDir, k, l.e1);  // e1 here, e2 below
        setLane(lightN, k, l.normal);
        lightArea[k] = l.area;
      } else if (l.kind == LightKind::Point) {
        setLane(lightP, k, l.position);
      } else if (l.kind == LightKind::Directional) {
        setLane(lightDir, k, l.direction);
      }
    }
    // Distribution1D::probability, lane-parallel.
    pmf = lightTotal > 0 ? pmf / lightTotal : splat(0.0f);
    V3 e2 = zero3();
    for (int k = 0; k < kWidth; ++k)
      if (lightCount > 0 && kind[k] == int32_t(LightKind::Triangle))
        setLane(e2, k, lights.light(size_t(lo[k])).e2);

    const vi isTri = kind == int32_t(LightKind::Triangle);
    const vi isPoint = kind == int32_t(LightKind::Point);
    const vi isDir = kind == int32_t(LightKind::Directional);
    const vi isEnv = kind == int32_t(LightKind::Environment);
    // Triangle: uniform barycentrics; point: the position; directional/environment: a
    // direction (uniform sphere for the environment).
    const vf su = sqrt(uLightX);
    const V3 q = lightP + lightDir * (1.0f - su) + e2 * (uLightY * su);
    const V3 target = select(isTri, q, lightP);
    const V3 d = target - p;
    const vf dist2 = dot(d, d);
    const vf dist = sqrt(dist2);
    V3 wi = d * (1.0f / dist);
    wi = select(isDir, -lightDir, wi);
    if (anyTrue(isEnv)) {  // (the sincos only where a lane chose the environment)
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
    const vf lightPdf = simd::select(isTri, pmf * dist2 / (cosL * lightArea),
                                     simd::select(isEnv, pmf * kInv4Pi, pmf));
    const V3 Li = select(isPoint, Le * (1.0f / dist2), Le);
    const vi delta = isPoint | isDir;
    lightOk &= lightPdf > 0.0f;
    // The Lambert lobe towards wi (Bsdf::evalAll): both sides above the geometric normal.
    const vf cosI = dot(ns, wi), cosO = dot(ns, wo);
    const vi lobeSees = (dot(wi, ng) > 0.0f) & (cosI > 0.0f) & (cosO > 0.0f);
    const vf lobePdf = cosI * kInvPi;
    const V3 f = kd * simd::select(lobeSees, cosI * kInvPi, splat(0.0f));
    lightOk &= lobeSees & ((kd.x > 0.0f) | (kd.y > 0.0f) | (kd.z > 0.0f));
    const vf misW = simd::select(delta, splat(1.0f), powerHeuristic(lightPdf, lobePdf));
    const V3 contribution = beta * f * Li * (misW / lightPdf);
    // The shadow ray: off the surface on the light's side, to just off the light.
    const V3 shadowO = offsetOrigin(p, select(dot(wi, ng) > 0.0f, ng, -ng));
    const V3 lightOffsetN =
        select(cosL > 0.0f, select(dot(lightN, wi) < 0.0f, lightN, -lightN), lightN);
    const V3 targetOff = select(isTri, offsetOrigin(q, lightOffsetN), lightP);
    const V3 toTarget = targetOff - shadowO;
    const vf targetDist = sqrt(dot(toTarget, toTarget));
    const vi finite = isTri | isPoint;
    const V3 shadowD = select(finite, toTarget * (1.0f / targetDist), wi);
    const vf shadowMax = simd::select(finite, targetDist * (1 - 1e-4f), splat(INFINITY));
    lightOk &= ~finite | (targetDist > 0.0f);

    // BSDF sample: cosine-weighted about ns; reflection only (above ng).
    const V3 local = cosineHemisphere(uDirX, uDirY);
    const V3 wiB = toWorld(ns, local);
    const vf pdfB = local.z * kInvPi;
    vi goOn = active & (cosO > 0.0f) & (pdfB > 0.0f) & (dot(wiB, ng) > 0.0f);
    // f cos / pdf of the Lambert lobe is Kd.
    V3 betaNext = beta * kd;
    const vf maxBeta = max(betaNext.x, max(betaNext.y, betaNext.z));
    goOn &= maxBeta > 0.0f;
    const vi roulette = segment >= kRouletteStart;
    const vf survive = min(splat(1.0f), maxBeta);
    goOn &= ~roulette | (uRoulette < survive);
    betaNext = select(roulette, betaNext * (1.0f / survive), betaNext);
    const V3 nextO = offsetOrigin(p, ng);

    // Scatter back.
    for (int k = 0; k < count; ++k) {
      const uint32_t i = lanes[k];
      b.setRadiance(i, lane(L, k));
      if (lightOk[k]) {
        b.sox[i] = shadowO.x[k], b.soy[i] = shadowO.y[k], b.soz[i] = shadowO.z[k];
        b.sdx[i] = shadowD.x[k], b.sdy[i] = shadowD.y[k], b.sdz[i] = shadowD.z[k];
        b.sMax[i] = shadowMax[k];
        b.shR[i] = contribution.x[k], b.shG[i] = contribution.y[k], b.shB[i] = contribution.z[k];
        b.shadowIds.push_back(i);
      }
      if (!goOn[k]) continue;
      const float footprint = b.coneWidth[i] + b.coneSpread[i] * b.hits[i].t;
      b.coneWidth[i] = footprint;
      b.coneSpread[i] += 0.1f;
      b.prevDelta[i] = 0;
      b.prevPdfEnv[i] = b.prevPdfTraced[i] = pdfB[k];
      b.prevPx[i] = p.x[k], b.prevPy[i] = p.y[k], b.prevPz[i] = p.z[k];
      b.reflectionMap[i] = -1;
      b.setRay(i, lane(nextO, k), lane(wiB, k));
      b.setBeta(i, lane(betaNext, k));
      b.segment[i] = segment[k] + 1;
      live.push_back(i);
    }
  }
}

namespace {
// Lane-wise IEEE operations and no FMA contraction make the two versions agree bit for bit
// (tests/statistical/determinism_test.cpp runs both).
__attribute__((target("avx2"))) void shadeDiffuseAvx2(const RenderScene& scene, PathBatch& b,
                                                      const uint32_t* ids, int n, int maxDepth,
                                                      std::vector<uint32_t>& live) {
  shadeDiffuseBody(scene, b, ids, n, maxDepth, live);
}
void shadeDiffuseBaseline(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n,
                          int maxDepth, std::vector<uint32_t>& live) {
  shadeDiffuseBody(scene, b, ids, n, maxDepth, live);
}
// ILLUM_SIMD=baseline forces the baseline version (for the cross-ISA identity test).
const bool kUseAvx2 = __builtin_cpu_supports("avx2") && [] {
  const char* v = std::getenv("ILLUM_SIMD");
  return !(v && std::string_view(v) == "baseline");
}();
}  // namespace

void shadeDiffuse(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n, int maxDepth,
                  std::vector<uint32_t>& live) {
  if (kUseAvx2)
    shadeDiffuseAvx2(scene, b, ids, n, maxDepth, live);
  else
    shadeDiffuseBaseline(scene, b, ids, n, maxDepth, live);
}

}  // namespace illum
