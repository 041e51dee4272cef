// The start of a batch's camera paths, eight lanes at a time: the pixel jitter (sampler
// dimensions 0 and 1, PathSampler), the camera ray (Camera::generate without differentials,
// the same bits) and the paths' initial state (resetPaths, path_tracer.h).
#pragma once

#include <cstdint>

#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// Paths [0, count) of `b`, whose px, py, seed and sample are set.
void startCameraPaths(const RenderScene& scene, PathBatch& b, int count, uint8_t aovs);

}  // namespace illum
