// The illum 10 shadow matte's hits in SIMD lanes: passMatte() of path_tracer.cpp for eight
// hits at a time. Lookdev's ground is such a matte, so about half of a lookdev render's camera
// rays end on it.
//
// At the first matte a camera ray meets, its light sample (camera dimensions 2-4) gives the
// unshadowed and shadowed sums (obj-mtl-spec.md §2.3.5), the shadowed one through the batch's
// shadow packets; then the path goes straight on. The lanes sample the light as the diffuse
// kernel does (diffuse_shading.h's sampleLightLanes), which for these light kinds is
// LightSet::sample's arithmetic, and do the rest in passMatte's order: the same bits. A lane
// whose light is the uniform environment (whose direction the lanes' sincos would round
// differently) takes the scalar passMatte instead, in its place in the bucket.
#pragma once

#include <cstdint>
#include <vector>

#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// The scalar pass for path i (passMatte): whether the path goes on.
using MatteFallback = bool (*)(void* context, uint32_t i);

// Passes paths ids[0, n) (hits on mesh triangles of illum 10 mattes without maps, in a scene
// with scene.laneLights) through their mattes. Paths that go on are appended to `next`, and
// queued shadow rays to b.shadowIds, in the order passMatte would append them. A path that has
// passed through more than maxPassThroughs surfaces stops.
void passMattes(const RenderScene& scene, PathBatch& b, const uint32_t* ids, int n,
                int maxPassThroughs, std::vector<uint32_t>& next, MatteFallback fallback,
                void* context);

}  // namespace illum
