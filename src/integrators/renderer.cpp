#include "integrators/renderer.h"

#include <tbb/blocked_range.h>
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

  const bool needDifferentials = scene.textures && scene.textures->anyMaps();
  auto renderTile = [&](int tile) {
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, settings.width);
    const int y1 = std::min(y0 + kTileSize, settings.height);
    uint64_t tileInvalid = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const uint32_t seed = pixelSeed(x, y, settings.seed);
        double r = 0, g = 0, b = 0, a = 0;
        double matteUnshadowed = 0, matteShadowed = 0;
        int matteSamples = 0;
        for (int s = 0; s < settings.spp; ++s) {
          PathSampler sampler(seed, uint32_t(s));
          sampler.startCamera();
          Vec2f jitter = sampler.next2();  // box filter over the pixel (dimensions 0, 1)
          CameraRay ray =
              scene.camera.generate(float(x) + jitter.x, float(y) + jitter.y, needDifferentials);
          PathResult result = tracePath(scene, ray, sampler, settings.maxDepth);
          if (result.matte) {
            ++matteSamples;
            matteUnshadowed += result.matteUnshadowed;
            matteShadowed += result.matteShadowed;
          } else {
            a += result.alpha;
          }
          if (!isFinite(result.radiance)) {
            ++tileInvalid;
            continue;
          }
          r += result.radiance.x;
          g += result.radiance.y;
          b += result.radiance.z;
        }
        float* px = image.at(x, y);
        const double inv = 1.0 / settings.spp;
        px[0] = float(r * inv);
        px[1] = float(g * inv);
        px[2] = float(b * inv);
        // Shadow matte (illum 10): alpha = 1 - shadowed / unshadowed light, as a ratio of the
        // sums over the pixel's samples (obj-mtl-spec.md §2.3.5).
        if (matteSamples > 0 && matteUnshadowed > 0)
          a += matteSamples * std::clamp(1.0 - matteShadowed / matteUnshadowed, 0.0, 1.0);
        px[3] = float(a * inv);
      }
      if (progress)
        progress->samplesDone.fetch_add(uint64_t(x1 - x0) * uint64_t(settings.spp),
                                        std::memory_order_relaxed);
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
