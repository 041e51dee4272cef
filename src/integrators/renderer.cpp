#include "integrators/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "core/sampler.h"
#include "integrators/path_tracer.h"

namespace illum {

namespace {
constexpr int kTileSize = 16;
}

std::vector<int> passEnds(int spp, int passSpp) {
  std::vector<int> ends;
  for (int done = 0, next = 1; done < spp;) {
    const int size = passSpp > 0 ? passSpp : std::min(next, kMaxPassSpp);
    done = std::min(spp, done + size);
    ends.push_back(done);
    next = std::min(2 * next, kMaxPassSpp);  // (doubling forever would overflow)
  }
  return ends;
}

// What each thread keeps from tile to tile and pass to pass: its batch and its texture lookup
// state.
struct ThreadState {
  PathBatch batch;
  SceneTextures::OwnedThread texture;
};

struct Renderer::Impl {
  const RenderScene& scene;
  RenderSettings settings;
  int threads;
  tbb::task_arena arena;
  tbb::enumerable_thread_specific<ThreadState> states;

  Impl(const RenderScene& s, const RenderSettings& r)
      : scene(s),
        settings(r),
        threads(r.threads > 0 ? r.threads : tbb::info::default_concurrency()),
        arena(threads),
        states([this] {
          ThreadState t{PathBatch(std::max(1, settings.batchSize)), {nullptr, {nullptr}}};
          if (scene.textures) t.texture = scene.textures->newThread();
          return t;
        }) {}

  // Adds samples [begin, end) of the pixels of one tile; returns the NaN/Inf samples dropped.
  uint64_t renderTile(Film& film, int tile, int begin, int end, RenderProgress* progress) {
    const int tilesX = (film.width() + kTileSize - 1) / kTileSize;
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, film.width());
    const int y1 = std::min(y0 + kTileSize, film.height());
    const int w = x1 - x0, pixels = w * (y1 - y0);
    uint32_t seeds[kTileSize * kTileSize];
    for (int p = 0; p < pixels; ++p) seeds[p] = pixelSeed(x0 + p % w, y0 + p / w, settings.seed);
    ThreadState& state = states.local();
    PathBatch& batch = state.batch;
    // As many whole samples of every pixel of the tile as fit in one batch.
    const int perBatch = std::max(1, std::min(end - begin, settings.batchSize / pixels));
    uint64_t invalid = 0;
    for (int s0 = begin; s0 < end; s0 += perBatch) {
      const int n = std::min(perBatch, end - s0);
      if (batch.capacity < pixels * n) batch.resize(pixels * n);
      batch.count = pixels * n;
      for (int p = 0; p < pixels; ++p)
        for (int k = 0; k < n; ++k)
          startCameraPath(scene, batch, uint32_t(p * n + k), uint32_t(x0 + p % w),
                          uint32_t(y0 + p / w), seeds[p], uint32_t(s0 + k));
      tracePaths(scene, batch, settings.maxDepth, state.texture.get());
      for (int p = 0; p < pixels; ++p) {
        PixelSums& sum = film.at(x0 + p % w, y0 + p / w);
        for (int k = 0; k < n; ++k) {
          const uint32_t i = uint32_t(p * n + k);
          if (batch.matte[i]) {
            ++sum.matteSamples;
            sum.matteUnshadowed += batch.matteUnshadowed[i];
            sum.matteShadowed += batch.matteShadowed[i];
          } else {
            sum.a += batch.alpha[i];
          }
          const Vec3f radiance = batch.radiance(i);
          if (!isFinite(radiance)) {
            ++invalid;
            continue;
          }
          sum.r += radiance.x;
          sum.g += radiance.y;
          sum.b += radiance.z;
        }
      }
      if (progress)
        progress->samplesDone.fetch_add(uint64_t(pixels) * uint64_t(n), std::memory_order_relaxed);
    }
    return invalid;
  }
};

Renderer::Renderer(const RenderScene& scene, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(scene, settings)) {}
Renderer::~Renderer() = default;
int Renderer::threads() const { return impl_->threads; }

uint64_t Renderer::renderPass(Film& film, int end, RenderProgress* progress) {
  const int begin = film.samples();
  if (end <= begin) return 0;
  const int tiles =
      ((film.width() + kTileSize - 1) / kTileSize) * ((film.height() + kTileSize - 1) / kTileSize);
  std::atomic<uint64_t> invalid{0};
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t)
        if (uint64_t n = impl_->renderTile(film, t, begin, end, progress))
          invalid.fetch_add(n, std::memory_order_relaxed);
    });
  });
  film.setSamples(end);
  return invalid.load();
}

ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats) {
  if (progress)
    progress->samplesTotal =
        uint64_t(settings.width) * uint64_t(settings.height) * uint64_t(settings.spp);
  const auto start = std::chrono::steady_clock::now();
  Renderer renderer(scene, settings);
  Film film(settings.width, settings.height);
  uint64_t invalid = 0;
  for (int end : passEnds(settings.spp, settings.passSpp))
    invalid += renderer.renderPass(film, end, progress);
  if (stats) {
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->samples = uint64_t(settings.width) * uint64_t(settings.height) * uint64_t(settings.spp);
    stats->invalidSamples = invalid;
    stats->threads = renderer.threads();
  }
  return film.resolve();
}

}  // namespace illum
