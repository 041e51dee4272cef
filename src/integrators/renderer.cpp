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

ImageRGBA renderImage(const RenderScene& scene, const RenderSettings& settings,
                      RenderProgress* progress, RenderStats* stats) {
  ImageRGBA image(settings.width, settings.height);
  const int tilesX = (settings.width + kTileSize - 1) / kTileSize;
  const int tilesY = (settings.height + kTileSize - 1) / kTileSize;
  const int tiles = tilesX * tilesY;
  if (progress)
    progress->samplesTotal =
        uint64_t(settings.width) * uint64_t(settings.height) * uint64_t(settings.spp);
  std::atomic<uint64_t> invalid{0};
  const auto start = std::chrono::steady_clock::now();
  const int batchSize = std::max(1, settings.batchSize);
  // What each thread keeps from tile to tile: its batch and its texture lookup state.
  struct ThreadState {
    PathBatch batch;
    SceneTextures::OwnedThread texture;
  };
  tbb::enumerable_thread_specific<ThreadState> threadStates([&] {
    ThreadState t{PathBatch(batchSize), {nullptr, {nullptr}}};
    if (scene.textures) t.texture = scene.textures->newThread();
    return t;
  });

  // Per-pixel sums over its samples, added in sample order (the determinism contract).
  struct PixelSums {
    double r = 0, g = 0, b = 0, a = 0;
    double matteUnshadowed = 0, matteShadowed = 0;
    int matteSamples = 0;
  };

  auto renderTile = [&](int tile) {
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, settings.width);
    const int y1 = std::min(y0 + kTileSize, settings.height);
    const int w = x1 - x0, pixels = w * (y1 - y0);
    PixelSums sums[kTileSize * kTileSize];
    uint32_t seeds[kTileSize * kTileSize];
    for (int p = 0; p < pixels; ++p) seeds[p] = pixelSeed(x0 + p % w, y0 + p / w, settings.seed);
    ThreadState& state = threadStates.local();
    PathBatch& batch = state.batch;
    // As many whole samples of every pixel of the tile as fit in one batch.
    const int perBatch = std::max(1, std::min(settings.spp, batchSize / pixels));
    uint64_t tileInvalid = 0;
    for (int s0 = 0; s0 < settings.spp; s0 += perBatch) {
      const int n = std::min(perBatch, settings.spp - s0);
      if (batch.capacity < pixels * n) batch.resize(pixels * n);
      batch.count = pixels * n;
      for (int p = 0; p < pixels; ++p)
        for (int k = 0; k < n; ++k)
          startCameraPath(scene, batch, uint32_t(p * n + k), uint32_t(x0 + p % w),
                          uint32_t(y0 + p / w), seeds[p], uint32_t(s0 + k));
      tracePaths(scene, batch, settings.maxDepth, state.texture.get());
      for (int p = 0; p < pixels; ++p) {
        PixelSums& sum = sums[p];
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
            ++tileInvalid;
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
    const double inv = 1.0 / settings.spp;
    for (int p = 0; p < pixels; ++p) {
      const PixelSums& sum = sums[p];
      float* px = image.at(x0 + p % w, y0 + p / w);
      px[0] = float(sum.r * inv);
      px[1] = float(sum.g * inv);
      px[2] = float(sum.b * inv);
      // Shadow matte (illum 10): alpha = 1 - shadowed / unshadowed light, as a ratio of the
      // sums over the pixel's samples (obj-mtl-spec.md §2.3.5).
      double a = sum.a;
      if (sum.matteSamples > 0 && sum.matteUnshadowed > 0)
        a += sum.matteSamples * std::clamp(1.0 - sum.matteShadowed / sum.matteUnshadowed, 0.0, 1.0);
      px[3] = float(a * inv);
    }
    if (tileInvalid) invalid.fetch_add(tileInvalid, std::memory_order_relaxed);
  };

  const int threads = settings.threads > 0 ? settings.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int t = r.begin(); t != r.end(); ++t) renderTile(t);
    });
  });

  if (stats) {
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats->samples = uint64_t(settings.width) * uint64_t(settings.height) * uint64_t(settings.spp);
    stats->invalidSamples = invalid.load();
    stats->threads = threads;
  }
  return image;
}

}  // namespace illum
