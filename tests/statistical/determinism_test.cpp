// The image is a pure function of scene, seed and spp: never of the thread count.
#include <gtest/gtest.h>

#include <cstring>

#include "test_scene.h"

namespace illum {
namespace {

TEST(Determinism, OneAndTwoThreadsGiveIdenticalPixels) {
  const std::string scene = std::string(ILLUM_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.toml";
  const std::vector<std::string> common = {"render.width=48", "render.height=40", "render.spp=8",
                                           "render.seed=7"};
  auto with = [&](int threads) {
    auto o = common;
    o.push_back("render.threads=" + std::to_string(threads));
    return testing::renderScene(scene, o);
  };
  auto one = with(1), two = with(2);
  ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
  EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), two.image.pixels.data(),
                           one.image.pixels.size() * sizeof(float)));
  // And the seed matters: another seed gives another image.
  auto o = common;
  o.back() = "render.seed=8";
  auto other = testing::renderScene(scene, o);
  EXPECT_NE(0, std::memcmp(one.image.pixels.data(), other.image.pixels.data(),
                           one.image.pixels.size() * sizeof(float)));
}

// Textured scenes too: texture lookups, bump and normal maps, reflection maps, displacement.
TEST(Determinism, TexturedScenesDoNotDependOnTheThreadCount) {
  for (const char* name :
       {"bump-spheres", "chrome-spheres", "displaced-plane", "texture-gallery"}) {
    const std::string scene =
        std::string(ILLUM_SOURCE_DIR) + "/scenes/" + name + "/" + name + ".toml";
    auto with = [&](int threads) {
      return testing::renderScene(scene, {"render.width=40", "render.height=32", "render.spp=4",
                                          "render.threads=" + std::to_string(threads)});
    };
    auto one = with(1), two = with(2);
    ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), two.image.pixels.data(),
                             one.image.pixels.size() * sizeof(float)))
        << name;
  }
}

// The wavefront integrator traces many paths together: neither the number of threads nor how
// many paths share a batch (one sample of a few pixels, or several samples of a whole tile)
// may change a bit. Scenes with glass, mirrors, dissolve, thin glass, the matte and textures.
TEST(Determinism, ThreadCountAndBatchSizeNeverChangeTheImage) {
  for (const char* name : {"cornell-spheres", "illum-models", "texture-gallery"}) {
    const std::string scene =
        std::string(ILLUM_SOURCE_DIR) + "/scenes/" + name + "/" + name + ".toml";
    auto with = [&](int threads, int batchSize) {
      return testing::renderScene(scene,
                                  {"render.width=40", "render.height=36", "render.spp=6",
                                   "render.threads=" + std::to_string(threads)},
                                  [&](RenderSettings& s) { s.batchSize = batchSize; });
    };
    const auto reference = with(1, 1024);
    for (auto [threads, batch] : {std::pair{2, 1024}, {3, 1024}, {1, 37}, {2, 5000}, {3, 1}}) {
      const auto other = with(threads, batch);
      ASSERT_EQ(reference.image.pixels.size(), other.image.pixels.size());
      EXPECT_EQ(0, std::memcmp(reference.image.pixels.data(), other.image.pixels.data(),
                               reference.image.pixels.size() * sizeof(float)))
          << name << ": " << threads << " threads, batches of " << batch << " paths";
    }
  }
}

}  // namespace
}  // namespace illum
