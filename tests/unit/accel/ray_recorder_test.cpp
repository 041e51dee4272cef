// The ray recorder (ILLUM_RECORD_RAYS) round-trips: every ray of a render's batched queries is in
// the file, grouped as it was traced, and replaying it gives the recorded results.
#include "accel/ray_recorder.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

#include "test_scene.h"

namespace illum {
namespace {

using testing::TempDir;

// A sphere on a ground plane under a white sky and a point light: camera rays, bounces that hit
// and escape, and shadow rays.
std::filesystem::path writeScene(const TempDir& dir) {
  dir.write("scene.mtl", "newmtl white\nKd 0.7 0.7 0.7\nillum 1\n");
  dir.write("scene.obj", "mtllib scene.mtl\n" + testing::uvSphereObj(0.5f, 16, 8, false, "white") +
                             "v -3 -0.5 -3\nv 3 -0.5 -3\nv 3 -0.5 3\nv -3 -0.5 3\nf -4 -1 -2 -3\n");
  return dir.write("scene.toml",
                   "obj = \"scene.obj\"\n"
                   "[camera]\nfrom = [0.0, 0.5, 3.0]\nto = [0.0, 0.0, 0.0]\nfov = 40.0\n"
                   "[render]\nwidth = 24\nheight = 16\nspp = 3\nmax_depth = 4\n"
                   "[environment]\ncolor = [1.0, 1.0, 1.0]\n"
                   "[[light]]\ntype = \"point\"\nposition = [1.0, 2.0, 1.0]\nintensity = 4.0\n");
}

struct Mix {
  uint64_t camera = 0, bounce = 0, shadow = 0;
};
Mix mixOf(const RecordedRays& rec) {
  Mix m;
  for (const RecordedRays::Batch& b : rec.batches)
    ((b.flags & kBatchOcclusion)  ? m.shadow
     : (b.flags & kBatchCoherent) ? m.camera
                                  : m.bounce) += b.count;
  return m;
}

TEST(RayRecorder, RecordsEveryBatchedRayAndReplaysToTheSameResults) {
  TempDir dir;
  PreparedScene prepared;
  Diagnostics diagnostics;
  prepared.description = loadSceneDescription(writeScene(dir), {});
  loadPreparedScene(prepared, {}, diagnostics);
  buildRender(prepared, diagnostics);
  RenderSettings settings = renderSettings(prepared.description.render);
  settings.threads = 2;
  settings.batchSize = 100;  // many batches (at least a sample of each pixel of a tile), 2 threads

  EXPECT_EQ(RayRecorder::active(), nullptr);
  const ImageRGBA plain = renderImage(*prepared.renderScene, settings, nullptr, nullptr);
  const auto file = dir.path() / "rays.bin";
  RayRecorder::start(file, 4096);  // small chunks: the threads' flushes interleave
  ASSERT_NE(RayRecorder::active(), nullptr);
  const ImageRGBA recorded = renderImage(*prepared.renderScene, settings, nullptr, nullptr);
  const uint64_t written = RayRecorder::stop();
  EXPECT_EQ(RayRecorder::active(), nullptr);
  EXPECT_EQ(plain.pixels, recorded.pixels);  // recording changes nothing

  const RecordedRays rec = readRecordedRays(file);
  ASSERT_EQ(rec.size(), written);
  uint64_t sum = 0;
  uint32_t maxBatch = 0;
  for (const RecordedRays::Batch& b : rec.batches) {
    EXPECT_EQ(b.first, sum);
    EXPECT_GT(b.count, 0u);
    sum += b.count;
    maxBatch = std::max(maxBatch, b.count);
  }
  EXPECT_EQ(sum, rec.size());
  const Mix mix = mixOf(rec);
  // One camera ray per sample, all in coherent batches.
  EXPECT_EQ(mix.camera, uint64_t(settings.width * settings.height * settings.spp));
  EXPECT_GT(mix.bounce, 0u);
  EXPECT_GT(mix.shadow, 0u);

  // Replaying batch by batch through the same RayScene gives the recorded results, bit for bit.
  const RayScene& rays = prepared.renderScene->rays;
  RecordedRays copy = rec;
  std::vector<uint32_t> ids(maxBatch);
  std::iota(ids.begin(), ids.end(), 0u);
  std::vector<RayHit> hits(ids.size());
  std::vector<uint8_t> blocked(ids.size());
  uint64_t hitCount = 0, missCount = 0, blockedCount = 0;
  for (const RecordedRays::Batch& b : rec.batches) {
    const RayArrays arrays = copy.arrays(b.first);
    if (b.flags & kBatchOcclusion) {
      rays.occluded(arrays, ids.data(), int(b.count), blocked.data());
      for (uint32_t k = 0; k < b.count; ++k) {
        ASSERT_EQ(uint32_t(blocked[k]), rec.geometry[b.first + k]);
        blockedCount += blocked[k];
      }
      continue;
    }
    rays.intersect(arrays, ids.data(), int(b.count), hits.data(), (b.flags & kBatchCoherent) != 0);
    for (uint32_t k = 0; k < b.count; ++k) {
      const uint64_t i = b.first + k;
      const RayHit& h = hits[k];
      ASSERT_NE(h.status, RayHit::Status::Untraceable);
      if (h.status == RayHit::Status::Miss) {
        ASSERT_EQ(rec.geometry[i], kNoHit);
        ++missCount;
        continue;
      }
      ASSERT_EQ(h.geometry, rec.geometry[i]);
      ASSERT_EQ(h.primitive, rec.primitive[i]);
      ASSERT_EQ(std::bit_cast<uint32_t>(h.t), std::bit_cast<uint32_t>(rec.hitT[i]));
      ++hitCount;
    }
  }
  EXPECT_GT(hitCount, 0u);
  EXPECT_GT(missCount, 0u);
  EXPECT_GT(blockedCount, 0u);
  EXPECT_LT(blockedCount, mix.shadow);
}

// An illum 10 ground under the sphere: only the camera rays meet it. Every later ray (the
// camera rays' continuations through it and the sphere's bounces, some of them heading down
// through the ground) skips the mattes, and so does every shadow ray; none hits the ground.
// Before, each bounce that met the ground stopped there to go on from it, and could lose a
// surface coplanar with it (the glass shader ball's base on the lookdev ground).
TEST(RayRecorder, OnlyCameraRaysMeetTheMatteGround) {
  TempDir dir;
  dir.write("scene.mtl", "newmtl white\nKd 0.7 0.7 0.7\nillum 1\nnewmtl ground\nillum 10\n");
  dir.write("scene.obj", "mtllib scene.mtl\n" + testing::uvSphereObj(0.5f, 16, 8, false, "white") +
                             "usemtl ground\nv -3 -0.5 -3\nv 3 -0.5 -3\nv 3 -0.5 3\nv -3 -0.5 3\n"
                             "f -4 -1 -2 -3\n");
  const auto toml = dir.write("scene.toml",
                              "obj = \"scene.obj\"\n"
                              "[camera]\nfrom = [0.0, 0.5, 3.0]\nto = [0.0, 0.0, 0.0]\nfov = 40.0\n"
                              "[render]\nwidth = 24\nheight = 16\nspp = 4\nmax_depth = 4\n"
                              "[environment]\ncolor = [1.0, 1.0, 1.0]\n");
  PreparedScene prepared;
  Diagnostics diagnostics;
  prepared.description = loadSceneDescription(toml, {});
  loadPreparedScene(prepared, {}, diagnostics);
  buildRender(prepared, diagnostics);
  const RenderScene& scene = *prepared.renderScene;
  ASSERT_TRUE(scene.mattesHidden);
  const uint32_t groundFirst = uint32_t(scene.mesh->triangleCount() - 2);
  RenderSettings settings = renderSettings(prepared.description.render);
  settings.threads = 1;
  const auto file = dir.path() / "rays.bin";
  RayRecorder::start(file);
  renderImage(scene, settings, nullptr, nullptr);
  RayRecorder::stop();
  const RecordedRays rec = readRecordedRays(file);

  uint64_t cameraOnGround = 0, bounces = 0, downThroughGround = 0, shadows = 0;
  for (const RecordedRays::Batch& b : rec.batches)
    for (uint64_t i = b.first; i < b.first + b.count; ++i) {
      const bool onGround =
          rec.geometry[i] == scene.meshGeometry && rec.primitive[i] >= groundFirst;
      if (b.flags & kBatchOcclusion) {
        EXPECT_EQ(rec.mask[i], kRaySkipsHidden);
        ++shadows;
      } else if (b.flags & kBatchCoherent) {
        EXPECT_EQ(rec.mask[i], kRaySeesEverything);
        cameraOnGround += onGround;
      } else {
        ASSERT_EQ(rec.mask[i], kRaySkipsHidden) << "ray " << i;
        ASSERT_FALSE(onGround) << "ray " << i;
        ++bounces;
        // Above the ground, heading down into the square, and seeing nothing: through it.
        if (rec.oy[i] > -0.5f && rec.dy[i] < 0 && rec.geometry[i] == kNoHit) {
          const float t = (-0.5f - rec.oy[i]) / rec.dy[i];
          downThroughGround += std::abs(rec.ox[i] + t * rec.dx[i]) < 2.9f &&
                               std::abs(rec.oz[i] + t * rec.dz[i]) < 2.9f;
        }
      }
    }
  EXPECT_GT(cameraOnGround, 0u);
  EXPECT_GT(shadows, 0u);
  EXPECT_GT(downThroughGround, 0u);
  EXPECT_GT(bounces, downThroughGround);
}

TEST(RayRecorder, NothingRecordedWritesNoFile) {
  TempDir dir;
  RayRecorder::start(dir.path() / "none.bin");
  EXPECT_EQ(RayRecorder::stop(), 0u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "none.bin"));
  EXPECT_EQ(RayRecorder::stop(), 0u);  // nothing recording: a no-op
}

TEST(RayRecorder, MalformedFilesAreErrors) {
  TempDir dir;
  EXPECT_THROW(readRecordedRays(dir.path() / "missing.bin"), std::runtime_error);
  EXPECT_THROW(readRecordedRays(dir.write("short.bin", "ILLUMRAY")), std::runtime_error);
  EXPECT_THROW(readRecordedRays(dir.write("other.bin", std::string(64, 'x'))), std::runtime_error);
}

// ILLUM_RECORD_RAYS on the command line: the file is complete when illum exits, and truncating
// it is detected.
TEST(RayRecorder, EnvironmentVariableRecordsARender) {
  TempDir dir;
  const auto scene = writeScene(dir);
  const auto file = dir.path() / "cli.bin";
  const std::string cmd = "ILLUM_RECORD_RAYS='" + file.string() + "' '" + ILLUM_BINARY +
                          "' render '" + scene.string() + "' -o '" +
                          (dir.path() / "out.exr").string() + "' --progress none 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string output;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  const RecordedRays rec = readRecordedRays(file);
  EXPECT_EQ(mixOf(rec).camera, uint64_t(24 * 16 * 3));
  EXPECT_NE(output.find("recorded " + std::to_string(rec.size()) + " rays"), std::string::npos)
      << output;

  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 40);
  EXPECT_THROW(readRecordedRays(file), std::runtime_error);
}

}  // namespace
}  // namespace illum
