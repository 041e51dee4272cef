#include "integrators/diffuse_kernel.h"

#include <immintrin.h>

#include <cstddef>

#include "core/triangle_corners.h"
#include "integrators/diffuse_shading.h"
#include "integrators/hit_gather.h"
#include "mtl/illum_table.h"

namespace illum {

using namespace simd;

bool kernelLobes(const MaterialParams& p, KernelMaterial& out) {
  if (p.pbr.enabled || p.unlit || p.matte || p.hasCoverage()) return false;
  // Kd in (0, 1]: one lobe, and the energy rule never scales it.
  const bool kdOk = maxComponent(p.kd) > 0 && maxComponent(p.kd) <= 1;
  if (p.model == 1 || ((p.model == 2 || p.model == 3 || p.model == 8) && maxComponent(p.ks) <= 0)) {
    if (!kdOk) return false;
    out = KernelMaterial{};
    out.kd = p.kd;
    return true;
  }
  if ((p.model != 2 && p.model != 3) || p.traceOff || p.reflectionMap >= 0) return false;
  const Bsdf bsdf = buildBsdf(p, referenceContext(1.0f));
  if (bsdf.lobeCount() != 2) return false;
  const Lobe &diffuse = bsdf.lobes()[0], &gloss = bsdf.lobes()[1];
  const LobeFlags seen = LobeFlags::TraceOff | LobeFlags::ReflectionMapped;
  if (diffuse.kind != LobeKind::Lambert || gloss.kind != LobeKind::Microfacet ||
      gloss.fresnel != microfacet_reflection::Fresnel::One || has(gloss.flags, seen))
    return false;
  out = KernelMaterial{};
  out.kd = diffuse.weight;
  out.ks = gloss.weight;
  out.alpha = gloss.alpha;
  out.pickDiffuse = bsdf.pick(0);
  out.pickGloss = bsdf.pick(1);
  out.gloss = true;
  return true;
}

namespace {

// Whether a hit's maps of `mm` change only Kd, Ks and Ns (map_Kd, map_Ks, map_Ns, decal), which
// kernelLobes then reads from the mapped material. (map_Ka plays no part in shading; disp
// changes the mesh, not the hits.) Not emission, coverage or the shading normal.
bool onlyLobeMaps(const MaterialMaps& mm) {
  return mm.ke < 0 && mm.d < 0 && mm.bump < 0 && mm.norm < 0 && mm.pr < 0 && mm.pm < 0 &&
         mm.ps < 0 && mm.rma < 0 && mm.orm < 0;
}

}  // namespace

void chooseKernelMaterials(RenderScene& scene) {
  scene.diffuseKernel.clear();
  scene.texturedKernel.clear();
  scene.kernelMaterials.clear();
  scene.laneLights = false;
  scene.kernelGloss = false;
  scene.kernelAreaLights = false;
  if (scene.shadowsNeedTransmittance || !scene.mesh) return;
  const LightSet& lights = scene.lights;
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light& l = lights.light(i);
    const bool supported = l.kind == LightKind::Triangle || l.kind == LightKind::Point ||
                           l.kind == LightKind::Directional || l.kind == LightKind::Environment;
    if (!supported) return;
    scene.kernelAreaLights |= l.kind == LightKind::Triangle;
  }
  for (size_t m = 0; m < scene.materials.size(); ++m)
    if (emissionVaries(scene, uint32_t(m))) return;  // (the lanes' lights are constant)
  scene.laneLights = true;
  if (!scene.mesh->vertexColors.empty()) return;
  scene.diffuseKernel.assign(scene.materials.size(), 0);
  scene.texturedKernel.assign(scene.materials.size(), 0);
  scene.kernelMaterials.assign(scene.materials.size(), KernelMaterial{});
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    const bool maps = scene.textures && scene.textures->maps(uint32_t(m)).any;
    const bool lobes = kernelLobes(scene.materials[m], scene.kernelMaterials[m]);
    scene.diffuseKernel[m] = !maps && lobes;
    scene.texturedKernel[m] = maps && lobes && onlyLobeMaps(scene.textures->maps(uint32_t(m))) &&
                              scene.textures->reflectionOf(uint32_t(m)) < 0;
    // (A textured material's hits have the GGX lobe where its base has one.)
    scene.kernelGloss |=
        (scene.diffuseKernel[m] || scene.texturedKernel[m]) && scene.kernelMaterials[m].gloss;
  }
}

namespace {

__attribute__((target("avx2"), always_inline)) inline simd::vf gatherAvx2(
    const std::vector<float>& v, __m256i i) {
  return simd::vf(_mm256_i32gather_ps(v.data(), i, 4));
}
template <typename T>
__attribute__((target("avx2"), always_inline)) inline simd::vi gatherAvx2(const std::vector<T>& v,
                                                                          __m256i i) {
  static_assert(sizeof(T) == 4);
  return simd::vi(_mm256_i32gather_epi32(reinterpret_cast<const int*>(v.data()), i, 4));
}

// The hits of paths lanes[0, 8) and their triangles, gathered; then each lane's surface. The
// corners are loaded lane by lane and transposed (core/triangle_corners.h) when the positions
// have their spare element, as the mesh builders leave them; else copied lane by lane.
__attribute__((target("avx2"))) void gatherHitsAvx2(const RenderScene& scene, const PathBatch& b,
                                                    const uint32_t* lanes, diffuse::HitLanes& h) {
  const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes));
  alignas(32) uint32_t triangles[simd::kWidth];
  gatherRayHitsAvx2(b.hits, i, &h.b1, &h.b2, nullptr, triangles);
  const TriangleMesh& mesh = *scene.mesh;
  lanes::V3* corners[3] = {&h.p0, &h.p1, &h.p2};
  if (hasSpareElement(mesh.positions)) {
    loadCornerLanesAvx2(mesh, triangles, corners);
  } else {
    for (int k = 0; k < simd::kWidth; ++k) {
      const uint32_t* index = &mesh.indices[3 * size_t(triangles[k])];
      for (int c = 0; c < 3; ++c) lanes::setLane(*corners[c], k, mesh.positions[index[c]]);
    }
  }
  for (int k = 0; k < simd::kWidth; ++k) diffuse::gatherSurface(scene, h, k, triangles[k]);
}

// The path half of the HitLanes of paths lanes[0, 8) (lanes past a group's end repeat its last
// path). AVX2 gathers each field in one instruction; the baseline loads lane by lane. The
// values are the same.
__attribute__((target("avx2"))) void gatherPathsAvx2(const PathBatch& b, const uint32_t* lanes,
                                                     diffuse::HitLanes& h) {
  const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes));
  h.dir = {gatherAvx2(b.dx, i), gatherAvx2(b.dy, i), gatherAvx2(b.dz, i)};
  h.beta = {gatherAvx2(b.betaR, i), gatherAvx2(b.betaG, i), gatherAvx2(b.betaB, i)};
  h.L = {gatherAvx2(b.lR, i), gatherAvx2(b.lG, i), gatherAvx2(b.lB, i)};
  h.prevP = {gatherAvx2(b.prevPx, i), gatherAvx2(b.prevPy, i), gatherAvx2(b.prevPz, i)};
  h.prevPdf = gatherAvx2(b.prevPdfTraced, i);
  h.segment = gatherAvx2(b.segment, i);
  h.seed = simd::vu(gatherAvx2(b.seed, i));
  h.sampleIndex = simd::vu(gatherAvx2(b.sample, i));
  for (int k = 0; k < simd::kWidth; ++k) h.prevDelta[k] = b.prevDelta[lanes[k]] ? -1 : 0;
}

void gatherPathsScalar(const PathBatch& b, const uint32_t* lanes, diffuse::HitLanes& h) {
  using lanes::setLane;
  for (int k = 0; k < simd::kWidth; ++k) {
    const uint32_t i = lanes[k];
    setLane(h.dir, k, b.direction(i));
    setLane(h.beta, k, b.beta(i));
    setLane(h.L, k, b.radiance(i));
    setLane(h.prevP, k, b.prevP(i));
    h.segment[k] = b.segment[i];
    h.prevDelta[k] = b.prevDelta[i] ? -1 : 0;
    h.prevPdf[k] = b.prevPdfTraced[i];
    h.seed[k] = b.seed[i];
    h.sampleIndex[k] = b.sample[i];
  }
}

}  // namespace

// The wavefront driver, compiled twice below: for AVX2 and for the baseline ISA. Each group of
// eight paths is gathered from the batch, shaded and scattered back.
template <bool kAvx2>
ILLUM_SIMD_INLINE void shadeDiffuseBody(const RenderScene& scene, PathBatch& b, const uint32_t* ids,
                                        int n, int maxDepth, float clampIndirect,
                                        std::vector<uint32_t>& live,
                                        const KernelMaterial* lobesOf) {
  using namespace diffuse;
  // (Raw pointers: the work lists' push_back would otherwise make the compiler reload every
  // array's pointer after each store.)
  float *const lR = b.lR.data(), *const lG = b.lG.data(), *const lB = b.lB.data();
  float *const sox = b.sox.data(), *const soy = b.soy.data(), *const soz = b.soz.data();
  float *const sdx = b.sdx.data(), *const sdy = b.sdy.data(), *const sdz = b.sdz.data();
  float* const sMax = b.sMax.data();
  float *const shR = b.shR.data(), *const shG = b.shG.data(), *const shB = b.shB.data();
  float *const ox = b.ox.data(), *const oy = b.oy.data(), *const oz = b.oz.data();
  float *const dx = b.dx.data(), *const dy = b.dy.data(), *const dz = b.dz.data();
  float* const tMax = b.tMax.data();
  float *const betaR = b.betaR.data(), *const betaG = b.betaG.data(), *const betaB = b.betaB.data();
  float *const coneWidth = b.coneWidth.data(), *const coneSpread = b.coneSpread.data();
  float *const prevPdfEnv = b.prevPdfEnv.data(), *const prevPdfTraced = b.prevPdfTraced.data();
  float *const prevPx = b.prevPx.data(), *const prevPy = b.prevPy.data(),
               *const prevPz = b.prevPz.data();
  uint8_t* const prevDelta = b.prevDelta.data();
  int32_t *const segment = b.segment.data(), *const reflectionMap = b.reflectionMap.data();
  float* const alpha = b.alpha.data();
  const RayHit* const hits = b.hits.data();

  const LightLanes lightTable = lightLanes(scene.lights);
  // What later segments read of the new vertex, kept only where something reads it: the ray
  // cone and the refl map (reset: a kernel lobe has none) only when a map is registered (maps
  // are all there is to read them; a scene without one still has a SceneTextures); the vertex
  // only for MIS at an area light (LightSet::pdfArea), the pdf of the lobes seeing the
  // environment only under one (escaped()).
  const bool keepMapState = scene.textures && scene.textures->textures().size() > 0;
  const bool keepEnvironmentPdf = scene.lights.environment().active();
  const bool keepPrevP = scene.kernelAreaLights;
  // 32-bit gather offsets reach every path's hit (gatherHitsAvx2 reads the triangles' corners
  // with 64-bit offsets).
  const bool gatherable = hitsGatherable(b.hits);
  // Under an environment map, the bucket's first bounce group of every path first, and the
  // map's samples for them all at once (Environment::sampleMany overlaps the searches' cache
  // misses; a lane that then chooses another light leaves its sample unused).
  const Environment& environment = scene.lights.environment();
  const bool mapAhead =
      environment.active() && !environment.isUniform() && scene.lights.environmentLight() >= 0;
  if (mapAhead) {
    b.drawnGroups.resize(size_t(n) * 4);
    b.envSlot.resize(size_t(n));
    b.envU.clear();
    for (int start = 0; start < n; start += kWidth) {
      const int count = std::min(kWidth, n - start);
      vu seed, index;
      vi seg;
      for (int k = 0; k < kWidth; ++k) {
        const uint32_t i = ids[start + std::min(k, count - 1)];
        seed[k] = b.seed[i], index[k] = b.sample[i], seg[k] = segment[i];
      }
      // (The fourth value, the lobe choice, only where a kernel material has two lobes.)
      vf g0[4] = {};
      sampleGroup<kAvx2>(seed, index, vu(2u + 3u * (vu)(seg - 1)), scene.kernelGloss ? 4 : 3, g0);
      for (int k = 0; k < count; ++k) {
        const size_t j = size_t(start + k);
        for (int c = 0; c < 4; ++c) b.drawnGroups[4 * j + size_t(c)] = g0[c][k];
        b.envSlot[j] = seg[k] < maxDepth ? int32_t(b.envU.size()) : -1;
        if (seg[k] < maxDepth) b.envU.push_back({g0[1][k], g0[2][k]});
      }
    }
    b.envSamples.resize(b.envU.size());
    environment.sampleMany(b.envU.data(), int(b.envU.size()), b.envSamples.data());
  }
  for (int start = 0; start < n; start += kWidth) {
    const int count = std::min(kWidth, n - start);
    const uint32_t* lanes = ids + start;
    // Lanes past `count` repeat the last path (their results are dropped).
    HitLanes h;
    h.ns = zero3();
    h.active = splati(0);
    uint32_t paths[kWidth];
    for (int k = 0; k < kWidth; ++k) {
      paths[k] = lanes[std::min(k, count - 1)];
      h.active[k] = k < count ? -1 : 0;
    }
    vf drawnGroup[4];
    EnvironmentLanes drawnEnvironment;
    if (mapAhead) {
      for (int k = 0; k < kWidth; ++k) {
        const size_t j = size_t(start + std::min(k, count - 1));
        for (int c = 0; c < 4; ++c) drawnGroup[c][k] = b.drawnGroups[4 * j + size_t(c)];
      }
      drawnEnvironment = environmentLanes(b.envSamples.data(), &b.envSlot[size_t(start)], count);
      h.drawnGroup = drawnGroup;
      h.drawnEnvironment = &drawnEnvironment;
    }
    // (kAvx2 is a constant: the baseline clone never calls the AVX2 functions.)
    if (kAvx2 && gatherable) {
      gatherHitsAvx2(scene, b, paths, h);
    } else {
      for (int k = 0; k < kWidth; ++k) {
        const RayHit& hit = hits[paths[k]];
        gatherHit(scene, h, k, hit.primitive, hit.u, hit.v);
      }
    }
    if (lobesOf)
      for (int k = 0; k < kWidth; ++k) setLobes(h, k, lobesOf[start + std::min(k, count - 1)]);
    if (kAvx2)
      gatherPathsAvx2(b, paths, h);
    else
      gatherPathsScalar(b, paths, h);
    ShadeLanes s;
    shadeHits<kAvx2>(scene, lightTable, h, maxDepth, clampIndirect, s);

    // Scatter back.
    for (int k = 0; k < count; ++k) {
      const uint32_t i = lanes[k];
      if (h.segment[k] == 1) alpha[i] = 1;  // camera-ray coverage
      lR[i] = s.L.x[k], lG[i] = s.L.y[k], lB[i] = s.L.z[k];
      if (s.shadow[k]) {
        sox[i] = s.shadowO.x[k], soy[i] = s.shadowO.y[k], soz[i] = s.shadowO.z[k];
        sdx[i] = s.shadowD.x[k], sdy[i] = s.shadowD.y[k], sdz[i] = s.shadowD.z[k];
        sMax[i] = s.shadowMax[k];
        shR[i] = s.contribution.x[k], shG[i] = s.contribution.y[k], shB[i] = s.contribution.z[k];
        b.shadowIds.push_back(i);
      }
      if (!s.goOn[k]) continue;
      if (keepMapState) {
        coneWidth[i] = coneWidth[i] + coneSpread[i] * hits[i].t;
        coneSpread[i] += coneSpreadOfBounce(s.pdf[k]);
        reflectionMap[i] = -1;
      }
      prevDelta[i] = 0;
      prevPdfTraced[i] = s.pdf[k];
      if (keepEnvironmentPdf) prevPdfEnv[i] = s.pdf[k];
      if (keepPrevP) prevPx[i] = s.p.x[k], prevPy[i] = s.p.y[k], prevPz[i] = s.p.z[k];
      ox[i] = s.nextO.x[k], oy[i] = s.nextO.y[k], oz[i] = s.nextO.z[k];
      dx[i] = s.nextD.x[k], dy[i] = s.nextD.y[k], dz[i] = s.nextD.z[k];
      tMax[i] = INFINITY;
      betaR[i] = s.betaNext.x[k], betaG[i] = s.betaNext.y[k], betaB[i] = s.betaNext.z[k];
      segment[i] = h.segment[k] + 1;
      live.push_back(i);
    }
  }
}

namespace {
// Lane-wise IEEE operations and no FMA contraction make the three versions agree bit for bit
// (tests/statistical/determinism_test.cpp runs both).
__attribute__((target("avx2"))) void shadeDiffuseAvx2(const RenderScene& scene, PathBatch& b,
                                                      const uint32_t* ids, int n, int maxDepth,
                                                      float clampIndirect,
                                                      std::vector<uint32_t>& live,
                                                      const KernelMaterial* lobes) {
  shadeDiffuseBody<true>(scene, b, ids, n, maxDepth, clampIndirect, live, lobes);
}
ILLUM_TARGET_AVX512 void shadeDiffuseAvx512(const RenderScene& scene, PathBatch& b,
                                            const uint32_t* ids, int n, int maxDepth,
                                            float clampIndirect, std::vector<uint32_t>& live,
                                            const KernelMaterial* lobes) {
  shadeDiffuseBody<true>(scene, b, ids, n, maxDepth, clampIndirect, live, lobes);
}
void shadeDiffuseBaseline(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n,
                          int maxDepth, float clampIndirect, std::vector<uint32_t>& live,
                          const KernelMaterial* lobes) {
  shadeDiffuseBody<false>(scene, b, ids, n, maxDepth, clampIndirect, live, lobes);
}
}  // namespace

void shadeDiffuse(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n, int maxDepth,
                  float clampIndirect, std::vector<uint32_t>& live, const KernelMaterial* lobes) {
  kernelClone(shadeDiffuseAvx512, shadeDiffuseAvx2, shadeDiffuseBaseline)(
      scene, b, ids, n, maxDepth, clampIndirect, live, lobes);
}

}  // namespace illum
