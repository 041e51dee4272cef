// Renders an image: tiles in parallel, each pixel's samples accumulated by one thread in sample
// order, so the result is the same bits for any thread count (DESIGN.md §7).
#pragma once

#include <atomic>
#include <cstdint>

#include "film/image.h"
#include "integrators/render_scene.h"

namespace illum {

struct RenderSettings {
  int width = 512, height = 512;
  int spp = 64;
  int maxDepth = 16;
  uint32_t seed = 0;
  int threads = 0;  // 0 = all cores
  // Paths each thread traces together (wavefront batch); never changes the image.
  int batchSize = 1024;
};

struct RenderProgress {
  std::atomic<uint64_t> samplesDone{0};
  uint64_t samplesTotal = 0;
};

struct RenderStats {
  double seconds = 0;
  uint64_t samples = 0;
  uint64_t invalidSamples = 0;  // NaN/Inf radiance, dropped (counted so the app can warn)
  int threads = 0;
};

ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats);

}  // namespace illum
