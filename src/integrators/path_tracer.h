// Unidirectional path tracing with next-event estimation and multiple importance sampling
// (power heuristic) over emissive triangles, analytic lights and the environment (DESIGN.md §6),
// with MTL dissolve as stochastic coverage and the illum 10 shadow matte.
#pragma once

#include "core/sampler.h"
#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// What tracePaths does besides tracing: the depth limit, the firefly clamp and the AOVs.
struct TraceSettings {
  // Path segments, the camera ray included: 1 sees emitters only, 2 adds direct lighting, ...
  int maxDepth = 16;
  // > 0: each contribution of light that bounced at least twice (three or more segments) is
  // scaled down to at most this maximum component, like Cycles' indirect sample clamp.
  float clampIndirect = 0;
  uint8_t aovs = 0;  // PathBatch::kAovShading | kAovSurface: what the paths record
};

// The state of paths [begin, begin + count) at their start, but for the camera ray and the
// pixel and sample (unit throughput, no radiance, segment 1, the camera's footprint, ...).
// startCameraPaths (camera_kernel.h) uses it.
void resetPaths(const RenderScene& scene, PathBatch& batch, uint32_t begin, uint32_t count,
                uint8_t aovs);

// Traces paths [0, batch.count) to the end, segment by segment over all live paths at once:
// batched intersection, shading grouped by material, batched shadow rays. Each path's result
// is left in the batch (radiance, alpha, matte sums) and is the same bits whatever the batch
// holds besides it. Passing through dissolved surfaces or a matte does not count as a segment.
// `texThread`: this thread's texture lookup state (null when the scene has no maps).
void tracePaths(const RenderScene& scene, PathBatch& batch, const TraceSettings& settings,
                TextureThread* texThread);

// Fraction of light that gets from `origin` along unit `dir` over `distance` (INFINITY: to the
// environment) through dissolved surfaces, thin glass and mattes; 0 when anything opaque is in
// the way.
float shadowTransmittance(const RenderScene& scene, TextureThread* texThread, const Vec3f& origin,
                          const Vec3f& dir, float distance);

// Shared with the classic integrator (classic.h).
// The surface interaction of a mesh hit seen from direction wo (before texture maps).
SurfaceInteraction surfaceAt(const TriangleMesh& mesh, const RayHit& hit, const Vec3f& wo);
// The material at a surface interaction: the material's own parameters, or, when it has maps,
// a copy with them applied (and `si.ns` perturbed by bump and normal maps). `rayDir` and
// `footprint` size the texture filter; `cameraRay` gives exact differentials before the first
// scattering.
const MaterialParams& materialAt(const RenderScene& scene, TextureThread* texThread,
                                 SurfaceInteraction& si, const Vec3f& rayDir, float footprint,
                                 const CameraRay* cameraRay, MaterialParams& mapped);
// Transmittance of the shadow ray from p (geometric normal ng) to a light sample.
float lightSampleTransmittance(const RenderScene& scene, TextureThread* texThread, const Vec3f& p,
                               const Vec3f& ng, const LightSample& ls);
// A light sample on an emitter whose emission varies (emissionVaries(): map_Ke, map_d, -halo)
// takes the emission a hit at its point sees instead of the light list's constant Ke d; false
// when that is black or the point is seen from behind. Other samples are unchanged (true).
bool mapLightSample(const RenderScene& scene, TextureThread* texThread, LightSample& ls);
// dP/du of the hit's triangle, the tangent anisotropic lobes align with.
Vec3f tangentAt(const TriangleMesh& mesh, const SurfaceInteraction& s);

}  // namespace illum
