// Unidirectional path tracing with next-event estimation and multiple importance sampling
// (power heuristic) over emissive triangles, analytic lights and the environment (DESIGN.md §6),
// with MTL dissolve as stochastic coverage and the illum 10 shadow matte.
#pragma once

#include "core/sampler.h"
#include "integrators/render_scene.h"

namespace illum {

struct PathResult {
  Vec3f radiance{0.0f};
  float alpha = 0;  // coverage seen by the camera ray (0 or 1 per sample)
  // The camera ray met a shadow matte (illum 10): its alpha comes from these light sums
  // (obj-mtl-spec.md §2.3.5): unshadowed and shadowed luminance of the same light samples.
  bool matte = false;
  float matteUnshadowed = 0, matteShadowed = 0;
};

// maxDepth counts path segments, the camera ray included: 1 sees emitters only, 2 adds direct
// lighting, and so on. Passing through dissolved surfaces or a matte does not count.
PathResult tracePath(const RenderScene& scene, const CameraRay& cameraRay, PathSampler& sampler,
                     int maxDepth);

// Fraction of light that gets from `origin` along unit `dir` over `distance` (INFINITY: to the
// environment) through dissolved surfaces, thin glass and mattes; 0 when anything opaque is in
// the way.
float shadowTransmittance(const RenderScene& scene, const Vec3f& origin, const Vec3f& dir,
                          float distance);

}  // namespace illum
