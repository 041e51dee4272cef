// Renders an image in passes of whole samples per pixel: tiles in parallel, each pixel's samples
// accumulated by one thread in sample order into a Film, so the result is the same bits for
// any thread count, batch size or pass schedule (DESIGN.md §7).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "film/film.h"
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
  // Samples per pixel of each pass: 0 = progressive (1, 2, 4, ... up to kMaxPassSpp, then
  // kMaxPassSpp at a time), N = N at a time. Never changes the image.
  int passSpp = 0;
};

inline constexpr int kMaxPassSpp = 32;

// The sample counts at which the passes of a render end: e.g. spp 20 progressive gives
// 1, 3, 7, 15, 20 (passes of 1, 2, 4, 8, 5 samples).
std::vector<int> passEnds(int spp, int passSpp);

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

// Renders passes: keeps its threads, their path batches and texture state from pass to pass.
class Renderer {
 public:
  Renderer(const RenderScene& scene, const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Adds samples [film.samples(), end) of every pixel to the film. Returns the NaN/Inf samples
  // dropped.
  uint64_t renderPass(Film& film, int end, RenderProgress* progress);
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The whole render, pass by pass (settings.passSpp), resolved.
ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats);

}  // namespace illum
