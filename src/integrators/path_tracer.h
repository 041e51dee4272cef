// Unidirectional path tracing with next-event estimation and multiple importance sampling
// (power heuristic) over emissive triangles, analytic lights and the environment (DESIGN.md §6).
#pragma once

#include "core/sampler.h"
#include "integrators/render_scene.h"

namespace illum {

struct PathResult {
  Vec3f radiance{0.0f};
  float alpha = 0;  // coverage seen by the camera ray
};

// maxDepth counts path segments, the camera ray included: 1 sees emitters only, 2 adds direct
// lighting, and so on.
PathResult tracePath(const RenderScene& scene, const CameraRay& cameraRay, PathSampler& sampler,
                     int maxDepth);

}  // namespace illum
