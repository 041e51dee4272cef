// The start of a batch's camera paths, eight lanes at a time: the pixel jitter (sampler
// dimensions 0 and 1), the camera ray and the paths' initial state, the same bits as
// startCameraPath (path_tracer.h) path by path.
#pragma once

#include <cstdint>

#include "integrators/path_batch.h"
#include "integrators/render_scene.h"

namespace illum {

// Paths [0, count) of `b`, whose px, py, seed and sample are set.
void startCameraPaths(const RenderScene& scene, PathBatch& b, int count, uint8_t aovs);

}  // namespace illum
