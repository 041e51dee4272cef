#include "integrators/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "core/sampler.h"
#include "integrators/camera_kernel.h"
#include "integrators/path_tracer.h"

namespace illum {

namespace {
// 32 x 32 pixels: a one-sample pass over a tile fills a batch of 1024 paths (PathBatch's
// default). With 16 x 16 tiles the progressive render's first passes (1, 1, 2 spp) traced
// batches of 256-512 paths, which pay the per-batch sorting and lane setup for fewer paths: a
// 512x512 16 spp lookdev render took 8% more CPU. The pixels do not depend on it.
constexpr int kTileSize = 32;
}  // namespace

std::vector<int> passEnds(int spp, int passSpp, int growth, int maxPass) {
  std::vector<int> ends;
  maxPass = std::max(1, maxPass);
  for (int done = 0, next = 1; done < spp;) {
    const int size = passSpp > 0 ? passSpp : std::min(next, maxPass);
    done = std::min(spp, done + size);
    ends.push_back(done);
    // (Growing forever would overflow.)
    next = int(std::min<int64_t>(int64_t(std::max(2, growth)) * next, maxPass));
  }
  return ends;
}

std::vector<int> passEnds(const RenderSettings& s) {
  const int total = s.spp - int(s.sampleBegin);
  std::vector<int> ends = passEnds(total, s.passSpp, s.passGrowth, s.maxPassSpp);
  if (s.adaptive()) {
    // Pixels may stop only at multiples of adaptiveMinSpp, whatever the pass schedule, so the
    // decisions (and the image) do not depend on it.
    const int step = std::max(1, s.adaptiveMinSpp);
    for (int c = step; c < total; c += step) ends.push_back(c);
    std::sort(ends.begin(), ends.end());
    ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  }
  return ends;
}

// What each thread keeps from tile to tile and pass to pass: its batch, the film pixel of each
// path in it and its texture lookup state.
struct ThreadState {
  PathBatch batch;
  std::vector<uint32_t> pixelOf, sampleOf;
  SceneTextures::OwnedThread texture;
};

struct Renderer::Impl {
  const RenderScene& scene;
  RenderSettings settings;
  PixelRegion region;
  TraceSettings trace;
  bool matte = false;
  int threads;
  // More threads than cores, when asked for (--threads): TBB's worker limit defaults to the
  // cores, and an arena asking for more got fewer, with a warning on stderr (which breaks
  // --progress json) and a summary that named the threads asked for.
  std::unique_ptr<tbb::global_control> workerLimit;
  tbb::task_arena arena;
  tbb::enumerable_thread_specific<ThreadState> states;

  Impl(const RenderScene& s, const RenderSettings& r)
      : scene(s),
        settings(r),
        region(r.fullRegion()),
        threads(r.threads > 0 ? r.threads : tbb::info::default_concurrency()),
        workerLimit(threads > tbb::info::default_concurrency()
                        ? std::make_unique<tbb::global_control>(
                              tbb::global_control::max_allowed_parallelism, size_t(threads))
                        : nullptr),
        arena(threads),
        states([this] {
          const int capacity = std::max(1, settings.batchSize);
          ThreadState t{PathBatch(capacity),
                        std::vector<uint32_t>(size_t(capacity)),
                        std::vector<uint32_t>(size_t(capacity)),
                        {nullptr, {nullptr}}};
          if (scene.textures) t.texture = scene.textures->newThread();
          return t;
        }) {
    trace.maxDepth = r.maxDepth;
    trace.clampIndirect = r.clampIndirect;
    const FilmChannels c = FilmChannels::forAovs(r.aovMask, false, false);
    if (c.albedo || c.normal) trace.aovs |= PathBatch::kAovShading;
    if (c.surface || c.ids) trace.aovs |= PathBatch::kAovSurface;
    for (const MaterialParams& m : scene.materials) matte |= m.matte;
  }

  bool converged(const Film& film, size_t pixel) const {
    if (!settings.adaptive()) return false;
    const uint32_t n = film.count(pixel);
    const uint32_t step = uint32_t(std::max(1, settings.adaptiveMinSpp));
    if (n < step || n % step != 0) return false;
    return film.relativeError(pixel, kAdaptiveFloor) < settings.noiseThreshold;
  }

  // Traces the batch's paths and adds them to the film.
  void flush(Film& film, ThreadState& state, int count, PassResult& result,
             RenderProgress* progress) {
    PathBatch& b = state.batch;
    b.count = count;
    startCameraPaths(scene, b, count, trace.aovs);
    tracePaths(scene, b, trace, state.texture.get());
    // (Only the AOVs the film keeps are copied: a lookdev render keeps the ids alone.)
    const FilmChannels& kept = film.channels();
    for (int k = 0; k < count; ++k) {
      const uint32_t i = uint32_t(k);
      SampleRecord r;
      r.radiance = b.radiance(i);
      r.alpha = b.alpha[i];
      r.matte = b.matte[i];
      r.matteUnshadowed = b.matteUnshadowed[i];
      r.matteShadowed = b.matteShadowed[i];
      if (trace.aovs) {
        r.hasShading = b.aovHas[i] & PathBatch::kAovShading;
        r.hasSurface = b.aovHas[i] & PathBatch::kAovSurface;
        if (kept.albedo) r.albedo = b.aovAlbedo[i];
        if (kept.normal) r.normal = b.aovNormal[i];
        if (kept.surface) r.position = b.aovPosition[i], r.depth = b.aovDepth[i];
        if (kept.ids) r.objectId = b.aovObject[i], r.materialId = b.aovMaterial[i];
      }
      if (!film.add(state.pixelOf[i], state.sampleOf[i], r)) ++result.invalidSamples;
    }
    result.samples += uint64_t(count);
    if (progress) progress->samplesDone.fetch_add(uint64_t(count), std::memory_order_relaxed);
  }

  // Adds samples up to count `end` to the pixels of one tile.
  void renderTile(Film& film, int tile, int end, PassResult& result, RenderProgress* progress,
                  const std::atomic<bool>* stop) {
    const int tilesX = (region.width() + kTileSize - 1) / kTileSize;
    const int x0 = region.x0 + (tile % tilesX) * kTileSize;
    const int y0 = region.y0 + (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, region.x1), y1 = std::min(y0 + kTileSize, region.y1);
    ThreadState& state = states.local();
    const int capacity = state.batch.capacity;
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t pixel = film.index(x, y);
        if (converged(film, pixel)) continue;
        const uint32_t seed = pixelSeed(x, y, settings.seed);
        for (uint32_t s = film.count(pixel); s < uint32_t(end); ++s) {
          const uint32_t index = settings.sampleBegin + s;
          // The pixel and sample; flush() starts the paths (camera_kernel.h).
          PathBatch& b = state.batch;
          b.px[size_t(n)] = uint32_t(x);
          b.py[size_t(n)] = uint32_t(y);
          b.seed[size_t(n)] =
              settings.independentSamples ? hashValues(seed, index, 0x1d5eedu) : seed;
          b.sample[size_t(n)] = settings.independentSamples ? 0 : index;
          state.pixelOf[size_t(n)] = uint32_t(pixel);
          state.sampleOf[size_t(n)] = index;
          if (++n == capacity) {
            flush(film, state, n, result, progress);
            n = 0;
            if (stop && stop->load(std::memory_order_relaxed)) {
              result.interrupted = true;
              return;
            }
          }
        }
      }
    if (n) flush(film, state, n, result, progress);
  }
};

Renderer::Renderer(const RenderScene& scene, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(scene, settings)) {}
Renderer::~Renderer() = default;
int Renderer::threads() const { return impl_->threads; }

Film Renderer::makeFilm() const {
  const RenderSettings& s = impl_->settings;
  return Film(impl_->region, FilmChannels::forAovs(s.aovMask, impl_->matte, s.adaptive()),
              s.sampleBegin);
}

void Renderer::resetFilm(Film& film) const {
  const RenderSettings& s = impl_->settings;
  const FilmChannels channels = FilmChannels::forAovs(s.aovMask, impl_->matte, s.adaptive());
  if (film.region() == impl_->region && film.channels() == channels &&
      film.sampleBegin() == s.sampleBegin && film.pixels() > 0)
    film.clear();
  else
    film = makeFilm();
}

bool Renderer::converged(const Film& film, size_t pixel) const {
  return impl_->converged(film, pixel);
}

PassResult Renderer::renderPass(Film& film, int end, RenderProgress* progress,
                                const std::atomic<bool>* stop) {
  const PixelRegion& region = impl_->region;
  const int tiles = ((region.width() + kTileSize - 1) / kTileSize) *
                    ((region.height() + kTileSize - 1) / kTileSize);
  tbb::enumerable_thread_specific<PassResult> results;
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
      PassResult& result = results.local();
      for (int t = r.begin(); t != r.end(); ++t) {
        if (stop && stop->load(std::memory_order_relaxed)) {
          result.interrupted = true;
          return;
        }
        impl_->renderTile(film, t, end, result, progress, stop);
      }
    });
  });
  PassResult total;
  for (const PassResult& r : results) {
    total.invalidSamples += r.invalidSamples;
    total.samples += r.samples;
    total.interrupted |= r.interrupted;
  }
  total.threadsUsed = int(results.size());
  return total;
}

Film renderFilm(const RenderScene& scene, const RenderSettings& settings, RenderProgress* progress,
                RenderStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  Renderer renderer(scene, settings);
  Film film = renderer.makeFilm();
  if (progress)
    progress->samplesTotal =
        uint64_t(film.pixels()) * uint64_t(settings.spp - settings.sampleBegin);
  PassResult total;
  for (int end : passEnds(settings)) {
    const PassResult r = renderer.renderPass(film, end, progress);
    total.invalidSamples += r.invalidSamples;
    total.samples += r.samples;
    total.threadsUsed = std::max(total.threadsUsed, r.threadsUsed);
  }
  if (stats) {
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->samples = total.samples;
    stats->invalidSamples = total.invalidSamples;
    stats->threads = renderer.threads();
    stats->threadsUsed = total.threadsUsed;
  }
  return film;
}

ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats) {
  return renderFilm(scene, settings, progress, stats).resolve(0).rgba;
}

}  // namespace illum
