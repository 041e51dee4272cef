#include "integrators/matte_kernel.h"

#include <immintrin.h>

#include <algorithm>
#include <cstddef>

#include "core/triangle_corners.h"
#include "integrators/diffuse_shading.h"
#include "integrators/hit_gather.h"

namespace illum {

namespace {

using namespace simd;
using namespace lanes;

// The light sample values (camera dimensions 2-4) of paths lanes[0, count) where the path's
// camera ray meets its first matte here: the light choice's u in `lightU`, the point's in
// `pointU0` and `pointU1`. Returns those lanes (the others' values are not set).
template <bool kAvx2>
ILLUM_SIMD_INLINE vi firstMatteSamples(const PathBatch& b, const uint32_t* lanes, int count,
                                       vf* lightU, vf* pointU0, vf* pointU1) {
  vi first = splati(0);
  vu seed, index;
  for (int k = 0; k < kWidth; ++k) {
    const uint32_t i = lanes[std::min(k, count - 1)];
    first[k] = k < count && b.segment[i] == 1 && !b.matte[i] ? -1 : 0;
    seed[k] = b.seed[i];
    index[k] = b.sample[i];
  }
  if (!anyTrue(first)) return first;
  vf g0[4], g1[4];
  sampleGroup<kAvx2>(seed, index, vu(splati(0)), 4, g0);  // dimensions 2, 3
  sampleGroup<kAvx2>(seed, index, vu(splati(1)), 1, g1);  // dimension 4
  *lightU = g0[2], *pointU0 = g0[3], *pointU1 = g1[0];
  return first;
}

// The hit half of a group's lanes, for paths lanes[0, 8): the triangle's corners, the hit's
// barycentrics, the ray's direction and the footprint at the hit, each field gathered in one
// AVX2 instruction (the corners loaded and transposed, core/triangle_corners.h). The lane loop
// it replaces took about 90 instructions per lane, a fifth of the matte lanes'.
struct MatteHitLanes {
  V3 p0, p1, p2, dir;
  vf b1, b2, footprint;
};
__attribute__((target("avx2"))) void gatherMatteHitsAvx2(const PathBatch& b,
                                                         const TriangleMesh& mesh,
                                                         const uint32_t* lanes, MatteHitLanes& h) {
  const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lanes));
  vf t;
  alignas(32) uint32_t triangles[kWidth];
  gatherRayHitsAvx2(b.hits, i, &h.b1, &h.b2, &t, triangles);
  V3* corners[3] = {&h.p0, &h.p1, &h.p2};
  loadCornerLanesAvx2(mesh, triangles, corners);
  h.dir = {vf(_mm256_i32gather_ps(b.dx.data(), i, 4)), vf(_mm256_i32gather_ps(b.dy.data(), i, 4)),
           vf(_mm256_i32gather_ps(b.dz.data(), i, 4))};
  // coneWidth + coneSpread * t, rounded twice as the scalar line is (no contraction).
  h.footprint =
      vf(_mm256_add_ps(_mm256_i32gather_ps(b.coneWidth.data(), i, 4),
                       _mm256_mul_ps(_mm256_i32gather_ps(b.coneSpread.data(), i, 4), __m256(t))));
}

// The driver, compiled for AVX2 and for the baseline ISA below (as the diffuse kernel's).
template <bool kAvx2>
ILLUM_SIMD_INLINE void passMattesBody(const RenderScene& scene, PathBatch& b, const uint32_t* ids,
                                      int n, int maxPassThroughs, std::vector<uint32_t>& next,
                                      MatteFallback fallback, void* context) {
  const LightSet& lights = scene.lights;
  const diffuse::LightLanes lightTable = diffuse::lightLanes(lights);
  const Environment& environment = lights.environment();
  const bool uniformEnvironment = environment.isUniform();
  const TriangleMesh& mesh = *scene.mesh;
  // (32-bit gather offsets reach every path's hit; the corners' loads need the spare element.)
  const bool gather = kAvx2 && hasSpareElement(mesh.positions) && hitsGatherable(b.hits);

  // The first mattes' sample values, and for a map its samples for all of them at once
  // (Environment::sampleMany overlaps the searches' cache misses; a lane that then chooses
  // another light leaves its sample unused).
  b.lightU.resize(size_t(n));
  b.envSlot.resize(size_t(n));
  b.envU.clear();
  for (int start = 0; start < n; start += kWidth) {
    const int count = std::min(kWidth, n - start);
    vf lightU, u0, u1;
    const vi first = firstMatteSamples<kAvx2>(b, ids + start, count, &lightU, &u0, &u1);
    for (int k = 0; k < count; ++k) {
      b.envSlot[size_t(start + k)] = first[k] ? int32_t(b.envU.size()) : -1;
      if (!first[k]) continue;
      b.lightU[size_t(start + k)] = lightU[k];
      b.envU.push_back({u0[k], u1[k]});
    }
  }
  const bool map = environment.active() && !uniformEnvironment && lights.environmentLight() >= 0;
  if (map) {
    b.envSamples.resize(b.envU.size());
    environment.sampleMany(b.envU.data(), int(b.envU.size()), b.envSamples.data());
  }

  for (int start = 0; start < n; start += kWidth) {
    const int count = std::min(kWidth, n - start);
    const uint32_t* lanes = ids + start;
    // Lanes past `count` repeat the last path (their results are dropped).
    V3 p0, p1, p2, dir;
    vf b1, b2, footprint, uLight, uLightX, uLightY;
    vi firstMatte;
    if (gather) {
      alignas(32) uint32_t paths[kWidth];
      for (int k = 0; k < kWidth; ++k) paths[k] = ids[start + std::min(k, count - 1)];
      MatteHitLanes h;
      gatherMatteHitsAvx2(b, mesh, paths, h);
      p0 = h.p0, p1 = h.p1, p2 = h.p2, dir = h.dir;
      b1 = h.b1, b2 = h.b2, footprint = h.footprint;
    }
    for (int k = 0; k < kWidth; ++k) {
      const int j = start + std::min(k, count - 1);
      if (!gather) {
        const uint32_t i = ids[j];
        const RayHit& hit = b.hits[i];
        const uint32_t* corner = &mesh.indices[3 * size_t(hit.primitive)];
        setLane(p0, k, mesh.positions[corner[0]]);
        setLane(p1, k, mesh.positions[corner[1]]);
        setLane(p2, k, mesh.positions[corner[2]]);
        b1[k] = hit.u;
        b2[k] = hit.v;
        setLane(dir, k, b.direction(i));
        footprint[k] = b.coneWidth[i] + b.coneSpread[i] * hit.t;
      }
      const int32_t slot = b.envSlot[size_t(j)];
      firstMatte[k] = k < count && slot >= 0 ? -1 : 0;
      uLight[k] = slot >= 0 ? b.lightU[size_t(j)] : 0.0f;
      uLightX[k] = slot >= 0 ? b.envU[size_t(slot)].x : 0.0f;
      uLightY[k] = slot >= 0 ? b.envU[size_t(slot)].y : 0.0f;
    }
    // hitPoint(): the point and the unit geometric normal, turned to face the ray.
    const vf b0 = 1.0f - b1 - b2;
    const V3 p = p0 * b0 + p1 * b1 + p2 * b2;
    const V3 e = cross(p1 - p0, p2 - p0);
    const vf len = sqrt(dot(e, e));
    const V3 facing = select(len > 0.0f, e * (1.0f / len), zero3());
    const V3 ng = select(dot(facing, -dir) > 0.0f, facing, -facing);
    const V3 onward = diffuse::offsetOrigin(p, -ng);

    // sampleMatteLight(): c = luminance(Li) cos / pdf where the sample is good.
    vi scalar = splati(0), shade = splati(0), empty = splati(0);
    vf c = splat(0.0f);
    diffuse::ShadowRayLanes ray{};
    if (anyTrue(firstMatte)) {
      diffuse::EnvironmentLanes drawn;
      if (map)
        drawn = diffuse::environmentLanes(b.envSamples.data(), &b.envSlot[size_t(start)], count);
      const diffuse::LightSampleLanes ls = diffuse::sampleLightLanes(
          lights, lightTable, p, firstMatte, uLight, uLightX, uLightY, map ? &drawn : nullptr);
      if (uniformEnvironment) scalar = firstMatte & ls.isEnv;
      const vf cosine = dot(ng, ls.wi);
      const vf lum = 0.2126f * ls.Li.x + 0.7152f * ls.Li.y + 0.0722f * ls.Li.z;
      c = lum * simd::select(0.0f < cosine, cosine, splat(0.0f)) / ls.pdf;
      shade = firstMatte & ls.ok & (c > 0.0f) & (abs(c) < INFINITY);
      ray = diffuse::shadowRayLanes(ls, p, ng);
      empty = ~ray.nonEmpty;
    }

    for (int k = 0; k < count; ++k) {
      const uint32_t i = lanes[k];
      if (scalar[k]) {
        if (fallback(context, i)) next.push_back(i);
        continue;
      }
      if (firstMatte[k]) {
        b.matte[i] = 1;
        if (shade[k]) {
          b.matteUnshadowed[i] += c[k];
          if (empty[k]) {
            b.matteShadowed[i] += c[k];
          } else {
            // Queued with the light samples' shadow rays; c * 1 and c * 0 are exact.
            b.sox[i] = ray.o.x[k], b.soy[i] = ray.o.y[k], b.soz[i] = ray.o.z[k];
            b.sdx[i] = ray.d.x[k], b.sdy[i] = ray.d.y[k], b.sdz[i] = ray.d.z[k];
            b.sMax[i] = ray.tMax[k];
            b.shR[i] = c[k], b.shG[i] = 0.0f, b.shB[i] = 0.0f;
            b.shadowIds.push_back(i);
            b.shadowMatte[i] = 1;
          }
        }
      }
      if (++b.passes[i] > maxPassThroughs) continue;
      b.setRay(i, lane(onward, k), lane(dir, k));
      b.coneWidth[i] = footprint[k];
      next.push_back(i);  // same direction, same segment, MIS state unchanged
    }
  }
}

__attribute__((target("avx2"))) void passMattesAvx2(const RenderScene& scene, PathBatch& b,
                                                    const uint32_t* ids, int n, int maxPassThroughs,
                                                    std::vector<uint32_t>& next,
                                                    MatteFallback fallback, void* context) {
  passMattesBody<true>(scene, b, ids, n, maxPassThroughs, next, fallback, context);
}
ILLUM_TARGET_AVX512 void passMattesAvx512(const RenderScene& scene, PathBatch& b,
                                          const uint32_t* ids, int n, int maxPassThroughs,
                                          std::vector<uint32_t>& next, MatteFallback fallback,
                                          void* context) {
  passMattesBody<true>(scene, b, ids, n, maxPassThroughs, next, fallback, context);
}
void passMattesBaseline(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n,
                        int maxPassThroughs, std::vector<uint32_t>& next, MatteFallback fallback,
                        void* context) {
  passMattesBody<false>(scene, b, ids, n, maxPassThroughs, next, fallback, context);
}

}  // namespace

void passMattes(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n,
                int maxPassThroughs, std::vector<uint32_t>& next, MatteFallback fallback,
                void* context) {
  kernelClone(passMattesAvx512, passMattesAvx2, passMattesBaseline)(
      scene, b, ids, n, maxPassThroughs, next, fallback, context);
}

}  // namespace illum
