// The paths one thread traces together (wavefront path tracing): the state of up to `capacity`
// paths in structure-of-arrays form, so that each stage (intersection, shading, shadow rays)
// runs over all live paths at once and Embree gets whole packets. Allocated once per thread,
// never per ray.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "accel/ray_scene.h"
#include "core/math.h"
#include "core/sampler.h"
#include "integrators/kernel_material.h"
#include "integrators/mapped_surfaces.h"
#include "lights/environment.h"

namespace illum {

// How much a bounce widens a ray cone (its spread, in radians), from the pdf of the direction
// it sampled: the half-angle of a cone of solid angle 1 / pdf, at most 0.1. A Lambert bounce
// (pdf <= 1/pi) widens by 0.1 as before; a near-mirror GGX lobe by about its own width, so the
// textures it reflects are filtered as sharply as the reflection is (a fixed 0.1 after any
// rough bounce halved a checker's contrast in a mirror of alpha 0.0014).
inline float coneSpreadOfBounce(float pdf) {
  constexpr float kMaxSpread = 0.1f;
  return pdf > 0 ? std::min(kMaxSpread, 1.0f / std::sqrt(kPi * pdf)) : kMaxSpread;
}

struct PathBatch {
  explicit PathBatch(int capacity = 0) { resize(capacity); }

  void resize(int n) {
    capacity = n;
    for (auto* v : {&ox,
                    &oy,
                    &oz,
                    &dx,
                    &dy,
                    &dz,
                    &tMax,
                    &sox,
                    &soy,
                    &soz,
                    &sdx,
                    &sdy,
                    &sdz,
                    &sMax,
                    &betaR,
                    &betaG,
                    &betaB,
                    &lR,
                    &lG,
                    &lB,
                    &shR,
                    &shG,
                    &shB,
                    &prevPdfEnv,
                    &prevPdfTraced,
                    &prevPx,
                    &prevPy,
                    &prevPz,
                    &coneWidth,
                    &coneSpread,
                    &alpha,
                    &matteUnshadowed,
                    &matteShadowed,
                    &aovDepth})
      v->assign(size_t(n), 0.0f);
    for (auto* v : {&px, &py, &sample, &seed, &rayMask, &live, &next, &shadowIds, &order})
      v->assign(size_t(n), 0);
    for (auto* v : {&segment, &passes, &reflectionMap}) v->assign(size_t(n), 0);
    for (auto* v : {&prevDelta, &matte, &blocked, &shadowMatte, &aovPending, &aovHas})
      v->assign(size_t(n), 0);
    for (auto* v : {&aovAlbedo, &aovNormal, &aovPosition}) v->assign(size_t(n), Vec3f(0.0f));
    for (auto* v : {&aovObject, &aovMaterial}) v->assign(size_t(n), 0);
    hits.assign(size_t(n), RayHit{});
  }

  RayArrays rays() {
    return {ox.data(), oy.data(), oz.data(), dx.data(), dy.data(), dz.data(), tMax.data()};
  }
  RayArrays shadowRays() {
    return {sox.data(), soy.data(), soz.data(), sdx.data(), sdy.data(), sdz.data(), sMax.data()};
  }
  Vec3f origin(uint32_t i) const { return {ox[i], oy[i], oz[i]}; }
  Vec3f direction(uint32_t i) const { return {dx[i], dy[i], dz[i]}; }
  void setRay(uint32_t i, const Vec3f& o, const Vec3f& d) {
    ox[i] = o.x, oy[i] = o.y, oz[i] = o.z;
    dx[i] = d.x, dy[i] = d.y, dz[i] = d.z;
    tMax[i] = INFINITY;
  }
  Vec3f beta(uint32_t i) const { return {betaR[i], betaG[i], betaB[i]}; }
  void setBeta(uint32_t i, const Vec3f& b) { betaR[i] = b.x, betaG[i] = b.y, betaB[i] = b.z; }
  Vec3f radiance(uint32_t i) const { return {lR[i], lG[i], lB[i]}; }
  void setRadiance(uint32_t i, const Vec3f& l) { lR[i] = l.x, lG[i] = l.y, lB[i] = l.z; }
  Vec3f prevP(uint32_t i) const { return {prevPx[i], prevPy[i], prevPz[i]}; }

  int capacity = 0;
  int count = 0;  // paths in use, [0, count)

  // Identity: the pixel, the sample index and the pixel's sampler seed of each path.
  std::vector<uint32_t> px, py, sample, seed;
  // The ray each live path traces next, and its hit.
  std::vector<float> ox, oy, oz, dx, dy, dz, tMax;
  std::vector<RayHit> hits;
  // Which geometries the ray meets (accel/ray_scene.h), set by tracePaths when the scene's
  // mattes are hidden from all but the camera's first (RenderScene::mattesHidden).
  std::vector<uint32_t> rayMask;
  // Throughput and radiance gathered so far.
  std::vector<float> betaR, betaG, betaB, lR, lG, lB;
  // Segment (camera ray = 1) and surfaces passed straight through.
  std::vector<int32_t> segment, passes;
  // MIS state of the last scattering vertex: delta, the BSDF pdfs of the direction it chose
  // (lobes seeing the environment / scene geometry) and its position.
  std::vector<uint8_t> prevDelta;
  std::vector<float> prevPdfEnv, prevPdfTraced, prevPx, prevPy, prevPz;
  // Ray cone for texture footprints; the `refl` map an escaping ray would see (-1: none).
  std::vector<float> coneWidth, coneSpread;
  std::vector<int32_t> reflectionMap;
  // Camera-ray coverage and the illum 10 matte's light sums (obj-mtl-spec.md §2.3.5).
  std::vector<float> alpha, matteUnshadowed, matteShadowed;
  std::vector<uint8_t> matte;
  // The shadow ray queued by this segment's light sample and the radiance it carries if
  // unblocked; or (shadowMatte) by the matte's light sample, carrying its shR to
  // matteShadowed.
  std::vector<float> sox, soy, soz, sdx, sdy, sdz, sMax, shR, shG, shB;
  std::vector<uint8_t> blocked, shadowMatte;
  // AOVs (film.h's SampleRecord): what each path still has to record (kAov* bits) and what it
  // has recorded: shading (albedo, normal) at the first non-delta hit, the surface (depth,
  // position, ids) where the camera ray stopped.
  static constexpr uint8_t kAovShading = 1, kAovSurface = 2;
  std::vector<uint8_t> aovPending, aovHas;
  std::vector<Vec3f> aovAlbedo, aovNormal, aovPosition;
  std::vector<float> aovDepth;
  std::vector<uint32_t> aovObject, aovMaterial;
  // Work lists: live paths, paths with a queued shadow ray, shading order (by material).
  std::vector<uint32_t> live, next, shadowIds, order;
  std::vector<uint32_t> materialCounts;   // counting-sort buckets for `order`
  std::vector<uint32_t> materialBuckets;  // each material's bucket (tracePaths)
  std::vector<uint32_t> bucketKeys;       // each live path's bucket (tracePaths)
  std::vector<uint32_t> bucketCounts;     // four interleaved histograms of them (tracePaths)
  MappedSurfaces mapped;                  // one textured bucket's hits (tracePaths)
  // A textured kernel material's hits that take the kernel, and their lobes (tracePaths).
  std::vector<uint32_t> kernelIds;
  std::vector<KernelMaterial> kernelLobes;
  // One bucket's environment light samples drawn ahead, their u, and each hit's sample in
  // them (-1: none) (tracePaths).
  std::vector<Vec2f> envU;
  std::vector<EnvironmentSample> envSamples;
  std::vector<PathSampler> envSamplers;  // the samplers that drew them
  std::vector<int32_t> envSlot;
  std::vector<float> lightU;       // the light choice's u of each hit of a lane bucket
  std::vector<float> drawnGroups;  // the diffuse kernel's first bounce group, 4 per hit
  // The rays of a bucket that left the scene towards an environment map, their directions and
  // what the map gives them (tracePaths).
  std::vector<uint32_t> escapeIds;
  std::vector<Vec3f> escapeDirections, escapeRadiance;
  std::vector<float> escapePdf;
};

}  // namespace illum
