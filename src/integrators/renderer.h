// Renders an image in passes of whole samples per pixel: tiles in parallel, each sample's
// result added to an exact-sum Film (film/film.h), so the result is the same bits for any
// thread count, batch size, pass schedule, interruption, crop or sample range (DESIGN.md §7).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "film/film.h"
#include "film/image.h"
#include "integrators/render_scene.h"

namespace illum {

inline constexpr int kMaxPassSpp = 32;

struct RenderSettings {
  int width = 512, height = 512;  // the full image
  int spp = 64;                   // samples per pixel of the whole render
  int maxDepth = 16;
  uint32_t seed = 0;
  int threads = 0;  // 0 = all cores
  // Paths each thread traces together (wavefront batch); never changes the image.
  int batchSize = 1024;
  // Samples per pixel of each pass: 0 = progressive (one, then each pass passGrowth times the
  // last, up to maxPassSpp at a time: by default 1, 2, 4, ... 32, then 32 at a time), N = N at
  // a time. Never changes the image.
  int passSpp = 0;
  int passGrowth = 2;
  int maxPassSpp = kMaxPassSpp;
  // The pixels rendered (--crop, --tile); empty = the full image.
  PixelRegion region;
  // Sample indices rendered: [sampleBegin, spp) (--samples A:B gives sampleBegin A, spp B).
  uint32_t sampleBegin = 0;
  float clampIndirect = 0;  // --clamp-indirect (path_tracer.h's TraceSettings); 0 = off
  uint32_t aovMask = 0;     // film.h's aovBit()s
  // --noise-threshold: pixels stop once the relative standard error of every channel of their
  // mean is below it, checked every adaptiveMinSpp samples from adaptiveMinSpp on. 0 = off.
  double noiseThreshold = 0;
  int adaptiveMinSpp = 16;
  // render.sampler = "independent": sample s of a pixel is point 0 of its own scrambled
  // sequence (seeded by the pixel and s), so samples are independent and uniform.
  bool independentSamples = false;

  PixelRegion fullRegion() const {
    return region.empty() ? PixelRegion{0, 0, width, height} : region;
  }
  bool adaptive() const { return noiseThreshold > 0; }
};

// Relative errors of means below this absolute level count as relative to it (dark pixels).
inline constexpr double kAdaptiveFloor = 1e-3;

// The sample counts (from sampleBegin) at which the passes of a render end: e.g. spp 20
// progressive gives 1, 3, 7, 15, 20 (passes of 1, 2, 4, 8, 5 samples). Adaptive renders also
// end a pass at every multiple of adaptiveMinSpp, where pixels may stop.
std::vector<int> passEnds(int spp, int passSpp, int growth = 2, int maxPass = kMaxPassSpp);
std::vector<int> passEnds(const RenderSettings& settings);

struct RenderProgress {
  std::atomic<uint64_t> samplesDone{0};
  uint64_t samplesTotal = 0;
};

struct PassResult {
  uint64_t invalidSamples = 0;  // NaN/Inf radiance, dropped (counted so the app can warn)
  uint64_t samples = 0;         // samples added
  bool interrupted = false;     // `stop` was raised: some pixels did not reach the pass's end
  int threadsUsed = 0;          // how many threads rendered tiles
};

// Renders passes: keeps its threads, their path batches and texture state from pass to pass.
class Renderer {
 public:
  Renderer(const RenderScene& scene, const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The film this render fills (its region, the channels its AOVs and matte need).
  Film makeFilm() const;
  // `film` emptied for this render: its storage kept when it has this render's layout (a
  // restarted --watch render then skips allocating and faulting in tens of MB), else a new one.
  void resetFilm(Film& film) const;
  // Adds samples up to count `end` (from sampleBegin) to every pixel still below it and, when
  // adaptive, not converged. When `stop` becomes true the batches in flight are finished and
  // the pass returns early; every pixel's samples are still a prefix of its range.
  PassResult renderPass(Film& film, int end, RenderProgress* progress,
                        const std::atomic<bool>* stop = nullptr);
  // Whether an adaptive render has stopped sampling pixel `p` (its error is below the
  // threshold at one of the check counts).
  bool converged(const Film& film, size_t pixel) const;
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RenderStats {
  double seconds = 0;
  uint64_t samples = 0;
  uint64_t invalidSamples = 0;
  int threads = 0;      // the arena's concurrency (render.threads, or every core)
  int threadsUsed = 0;  // the most threads that rendered tiles in one pass (<= threads)
};

// The whole render, pass by pass, into a new film.
Film renderFilm(const RenderScene& scene, const RenderSettings& settings, RenderProgress* progress,
                RenderStats* stats);
// renderFilm's RGBA.
ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats);

}  // namespace illum
