// The image is a pure function of scene, seed and spp: never of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "core/hash.h"
#include "film/exr_io.h"
#include "integrators/camera_kernel.h"
#include "integrators/path_tracer.h"
#include "temp_dir.h"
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
    EXPECT_EQ(reference.stats.threads, 1);
    EXPECT_EQ(reference.stats.threadsUsed, 1);
    for (auto [threads, batch] : {std::pair{2, 1024}, {3, 1024}, {1, 37}, {2, 5000}, {3, 1}}) {
      const auto other = with(threads, batch);
      // The thread count took effect: the arena has that many threads and no more rendered.
      EXPECT_EQ(other.stats.threads, threads) << name;
      EXPECT_LE(other.stats.threadsUsed, threads) << name;
      EXPECT_GE(other.stats.threadsUsed, 1) << name;
      ASSERT_EQ(reference.image.pixels.size(), other.image.pixels.size());
      EXPECT_EQ(0, std::memcmp(reference.image.pixels.data(), other.image.pixels.data(),
                               reference.image.pixels.size() * sizeof(float)))
          << name << ": " << threads << " threads, batches of " << batch << " paths";
    }
  }
}

// Nor the packet width of the ray queries (one ray at a time, 4, 8, 16: Embree's single-ray,
// packet and stream kernels, whose hit distances and barycentrics differ in their last bits
// between kernels and CPUs), since the hit's t and barycentrics are recomputed
// (accel/ray_scene.cpp). Scenes with triangles, analytic sphere lights, glass and textures.
TEST(Determinism, RayPacketWidthNeverChangesTheImage) {
  for (const char* name : {"cornell-spheres", "illum-models", "texture-gallery"}) {
    const std::string scene =
        std::string(ILLUM_SOURCE_DIR) + "/scenes/" + name + "/" + name + ".toml";
    auto with = [&](const char* width) {
      setenv("ILLUM_RAY_PACKET", width, 1);
      auto r = testing::renderScene(
          scene, {"render.width=40", "render.height=36", "render.spp=6", "render.threads=2"});
      unsetenv("ILLUM_RAY_PACKET");
      return r;
    };
    const auto reference = with("1");
    for (const char* width : {"4", "8", "16"}) {
      const auto other = with(width);
      ASSERT_EQ(reference.image.pixels.size(), other.image.pixels.size());
      EXPECT_EQ(0, std::memcmp(reference.image.pixels.data(), other.image.pixels.data(),
                               reference.image.pixels.size() * sizeof(float)))
          << name << ": packets of " << width;
    }
  }
}

// The comparisons above are only worth something if several threads really rendered at once:
// passes long enough (64 tiles, up to 32 spp each: about a second on this machine's two
// cores) that the second thread joins even on a loaded machine, and the same bits.
TEST(Determinism, TwoThreadsReallyShareTheWorkAndAgreeWithOne) {
  const std::string scene =
      std::string(ILLUM_SOURCE_DIR) + "/scenes/cornell-spheres/cornell-spheres.toml";
  auto with = [&](int threads) {
    return testing::renderScene(scene, {"render.width=128", "render.height=128", "render.spp=64",
                                        "render.threads=" + std::to_string(threads)});
  };
  const auto one = with(1);
  EXPECT_EQ(one.stats.threadsUsed, 1);
  // On a loaded machine (ctest -j) the second worker can wake too late to take a tile of any
  // pass: a few tries, each of which must agree with one thread, and one must use both.
  int mostThreadsUsed = 0;
  for (int attempt = 0; attempt < 5 && mostThreadsUsed < 2; ++attempt) {
    const auto two = with(2);
    EXPECT_EQ(two.stats.threads, 2);
    mostThreadsUsed = std::max(mostThreadsUsed, two.stats.threadsUsed);
    ASSERT_EQ(one.image.pixels.size(), two.image.pixels.size());
    EXPECT_EQ(0, std::memcmp(one.image.pixels.data(), two.image.pixels.data(),
                             one.image.pixels.size() * sizeof(float)));
  }
  EXPECT_EQ(mostThreadsUsed, 2) << "the second thread rendered no tile in five renders";
}

// Progressive passes: the image after N samples is the same bits however the samples were cut
// into passes (one pass, the doubling schedule, passes of 1 or 5), and a Film carried from pass
// to pass by hand resolves to the same image.
TEST(Determinism, PassScheduleNeverChangesTheImage) {
  for (const char* name : {"cornell-spheres", "illum-models", "texture-gallery"}) {
    const std::string scene =
        std::string(ILLUM_SOURCE_DIR) + "/scenes/" + name + "/" + name + ".toml";
    auto with = [&](int passSpp) {
      return testing::renderScene(scene, {"render.width=36", "render.height=30", "render.spp=11"},
                                  [&](RenderSettings& s) { s.passSpp = passSpp; });
    };
    const auto reference = with(11);  // one pass
    for (int passSpp : {0, 1, 5}) {
      const auto other = with(passSpp);
      EXPECT_EQ(0, std::memcmp(reference.image.pixels.data(), other.image.pixels.data(),
                               reference.image.pixels.size() * sizeof(float)))
          << name << ": passes of " << passSpp;
    }
    // Passes growing fourfold (1, 4, 4, 2 spp here).
    const auto fourfold = testing::renderScene(
        scene, {"render.width=36", "render.height=30", "render.spp=11"}, [](RenderSettings& s) {
          s.passGrowth = 4;
          s.maxPassSpp = 4;
        });
    EXPECT_EQ(0, std::memcmp(reference.image.pixels.data(), fourfold.image.pixels.data(),
                             reference.image.pixels.size() * sizeof(float)))
        << name << ": fourfold passes";
  }
}

TEST(Determinism, PassEndsCoverTheSamplesInOrder) {
  EXPECT_EQ(passEnds(20, 0), (std::vector<int>{1, 3, 7, 15, 20}));
  EXPECT_EQ(passEnds(1, 0), (std::vector<int>{1}));
  EXPECT_EQ(passEnds(7, 3), (std::vector<int>{3, 6, 7}));
  // Growing fourfold up to 64: 1, 4, 16, then 64 at a time; eightfold (lookdev's): 1, 8, 64.
  EXPECT_EQ(passEnds(64, 0, 4, 64), (std::vector<int>{1, 5, 21, 64}));
  EXPECT_EQ(passEnds(64, 0, 8, 64), (std::vector<int>{1, 9, 64}));
  EXPECT_EQ(passEnds(200, 0, 8, 64), (std::vector<int>{1, 9, 73, 137, 200}));
  EXPECT_EQ(passEnds(300, 0, 4, 64), (std::vector<int>{1, 5, 21, 85, 149, 213, 277, 300}));
  EXPECT_EQ(passEnds(1 << 20, 0, 4, 64).back(), 1 << 20);
  // Progressive passes stop growing at kMaxPassSpp samples.
  const std::vector<int> ends = passEnds(200, 0);
  for (size_t i = 1; i < ends.size(); ++i) EXPECT_LE(ends[i] - ends[i - 1], kMaxPassSpp);
  EXPECT_EQ(ends.back(), 200);
  // Long renders (more passes than doublings fit in an int) end too.
  EXPECT_EQ(passEnds(1 << 20, 0).back(), 1 << 20);
}

// The render starts its camera paths eight lanes at a time (startCameraPaths): each ray must be
// the scalar sampler's jitter through Camera::generate, bit for bit, and each path's state the
// start of a path, for perspective and orthographic cameras and a partial group of lanes.
TEST(Determinism, BatchedCameraPathsEqualOneByOne) {
  for (bool ortho : {false, true}) {
    RenderScene scene;
    Camera& c = scene.camera;
    c.orthographic = ortho;
    c.width = 37;
    c.height = 23;
    c.aspect = 37.0f / 23.0f;
    c.origin = Vec3f(0.3f, -1.2f, 5.5f);
    c.forward = normalize(Vec3f(-0.1f, 0.2f, -1.0f));
    c.right = normalize(cross(c.forward, Vec3f(0, 1, 0)));
    c.up = cross(c.right, c.forward);
    c.tanHalfFovY = 0.41f;
    c.halfHeight = 2.5f;
    scene.cameraFootprint = ortho ? 0.1f : 0.0f;
    scene.cameraSpread = ortho ? 0.0f : 0.02f;
    const int n = 21;
    PathBatch b(n);
    for (int i = 0; i < n; ++i) {
      b.px[size_t(i)] = hashValues(uint32_t(i), 1u) % 37;
      b.py[size_t(i)] = hashValues(uint32_t(i), 2u) % 23;
      b.seed[size_t(i)] = pixelSeed(int(b.px[size_t(i)]), int(b.py[size_t(i)]), 7u);
      b.sample[size_t(i)] = hashValues(uint32_t(i), 3u) % 300;
      b.segment[size_t(i)] = 5;  // left from an earlier batch: must be reset
      b.aovHas[size_t(i)] = 3;
    }
    startCameraPaths(scene, b, n, PathBatch::kAovShading);
    for (uint32_t i = 0; i < uint32_t(n); ++i) {
      PathSampler sampler(b.seed[i], b.sample[i]);
      sampler.startCamera();
      const Vec2f jitter = sampler.next2();
      const CameraRay ray = c.generate(float(b.px[i]) + jitter.x, float(b.py[i]) + jitter.y, false);
      EXPECT_EQ(b.origin(i), ray.origin) << ortho << " " << i;
      EXPECT_EQ(b.direction(i), ray.direction) << ortho << " " << i;
      EXPECT_EQ(b.tMax[i], INFINITY);
      EXPECT_EQ(b.beta(i), Vec3f(1.0f));
      EXPECT_EQ(b.radiance(i), Vec3f(0.0f));
      EXPECT_EQ(b.segment[i], 1);
      EXPECT_EQ(b.passes[i], 0);
      EXPECT_EQ(b.prevDelta[i], 1);
      EXPECT_EQ(b.prevPdfEnv[i], 0.0f);
      EXPECT_EQ(b.prevPdfTraced[i], 0.0f);
      EXPECT_EQ(b.prevP(i), Vec3f(0.0f));
      EXPECT_EQ(b.coneWidth[i], scene.cameraFootprint);
      EXPECT_EQ(b.coneSpread[i], scene.cameraSpread);
      EXPECT_EQ(b.reflectionMap[i], -1);
      EXPECT_EQ(b.alpha[i], 0.0f);
      EXPECT_EQ(b.matte[i], 0);
      EXPECT_EQ(b.matteUnshadowed[i], 0.0f);
      EXPECT_EQ(b.matteShadowed[i], 0.0f);
      EXPECT_EQ(b.aovPending[i], PathBatch::kAovShading);
      EXPECT_EQ(b.aovHas[i], 0);
    }
  }
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// A 64x32 lat-long environment map at `path`, texel (x, y) of radiance texel(x, y).
template <typename Texel>
void writeSky(const std::string& path, Texel texel) {
  ImageRGBA sky(64, 32);
  for (int y = 0; y < sky.height; ++y)
    for (int x = 0; x < sky.width; ++x) {
      const Vec3f c = texel(x, y);
      float* p = sky.at(x, y);
      p[0] = c.x, p[1] = c.y, p[2] = c.z, p[3] = 1;
    }
  ASSERT_EQ(writeExr(path, sky, ExrMetadata{}), "");
}

// The SIMD diffuse kernel (integrators/diffuse_kernel.h) computes the general path's estimator
// for the hits it takes, with the same sample dimensions, but not its bits: its sincos is our
// polynomial where the general path calls libm, and it takes the Lambert weight as Kd where the
// general path divides f cos by the pdf. So with and without the kernel the images agree to
// rounding: the mean difference is some 1e-9 of the image, and only the rare path that a
// rounding difference sends elsewhere changes a pixel by more than 1e-3. A kernel that dropped
// a MIS weight, a light or a bounce would move every pixel it shades.
//
// The kernel reads a scene's lights as lanes when there are at most eight (the Cornell scenes),
// and light by light otherwise: a floor under twelve emissive triangles and the default sky,
// and the same under an importance-sampled environment map; and Lambert and GGX materials
// (illum 2 and 3) lit by the map alone. A floor of textured materials (Lambert with map_Kd;
// Lambert and GGX with map_Kd, map_Ks and map_Ns) takes the kernel with each hit's mapped
// lobes, and the general path where a black texel leaves no Lambert lobe or an over-bright one
// a Kd above 1, and the kernel's hits record the AOVs the general path does.
TEST(Determinism, DiffuseKernelComputesTheGeneralPathsEstimator) {
  testing::TempDir dir("kernel-lights");
  std::string obj =
      "mtllib strip.mtl\nusemtl floor\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\n"
      "f 1 2 3\nf 1 3 4\nusemtl light\n";
  for (int i = 0; i < 12; ++i) {  // one downward-facing triangle each, in a ring at y = 2
    const double a = 6.283185307179586 * i / 12, c = std::cos(a) * 2, s = std::sin(a) * 2;
    obj += "v " + std::to_string(c) + " 2 " + std::to_string(s) + "\nv " + std::to_string(c + 0.3) +
           " 2 " + std::to_string(s) + "\nv " + std::to_string(c) + " 2 " +
           std::to_string(s + 0.3) + "\nf -3 -2 -1\n";
  }
  dir.write("strip.obj", obj);
  // (gloss and bright: Lambert and GGX, the kernel's two-lobe materials; bright's lobes sum
  // above 1, so the energy rule scales them.)
  dir.write("strip.mtl",
            "newmtl floor\nKd 0.7 0.7 0.7\nnewmtl light\nKd 0.5 0.5 0.5\nKe 4 4 3\n"
            "newmtl gloss\nKd 0.5 0.3 0.2\nKs 0.4 0.4 0.4\nNs 60\nillum 2\n"
            "newmtl bright\nKd 0.9 0.8 0.3\nKs 0.5 0.5 0.5\nNs 400\nillum 3\n");
  // A box on a floor under an environment map (importance sampled): a bright patch, a dim sky
  // and black texels, with the twelve lights of the strip.
  writeSky(dir.file("sky.exr"), [](int x, int y) {
    const bool patch = x > 10 && x < 18 && y > 5 && y < 11;
    const float v = (x * 7 + y * 3) % 11 == 0 ? 0.0f : patch ? 30.0f : 0.2f + 0.01f * float(x);
    return Vec3f(v, 0.9f * v, 0.7f * v + 0.05f);
  });
  // ... and a floor of the two-lobe materials lit by the map alone (the lights as lanes),
  // seen from above. (Nothing stands on it: the kernel's and the general path's directions
  // differ by rounding, which near grazing is a few parts in a thousand of the normal
  // component, and an edge standing on the floor would turn that into paths that hit it on one
  // side and miss it on the other, a difference of noise, not of estimator.)
  dir.write("gloss-floor.obj",
            "mtllib strip.mtl\nv -4 0 -4\nv 0 0 -4\nv 4 0 -4\nv -4 0 4\nv 0 0 4\nv 4 0 4\n"
            "usemtl gloss\nf 1 4 5 2\nusemtl bright\nf 2 5 6 3\n");
  dir.write("lit-by-map.toml",
            "obj = \"gloss-floor.obj\"\n[camera]\ntype = \"perspective\"\n"
            "from = [0.5, 3.0, 4.5]\nto = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov = 60\n"
            "[environment]\nmap = \"sky.exr\"\nintensity = 2\n");
  // The textured floor: a 16x16 map of colours in (0, 1) with black and over-bright texels.
  writeSky(dir.file("floor-map.exr"), [](int x, int y) {
    if ((x + 3 * y) % 13 == 0) return Vec3f(0.0f);
    if ((2 * x + y) % 17 == 0) return Vec3f(1.6f, 1.2f, 0.9f);
    return Vec3f(0.1f + 0.013f * float(x), 0.9f - 0.02f * float(y), 0.5f);
  });
  // Lambert with map_Kd; Lambert and GGX with map_Kd, map_Ks and map_Ns (the energy rule
  // scales the lobes where the over-bright texels push them above 1).
  dir.write("textured.mtl",
            "newmtl tex\nKd 0.9 0.8 0.9\nmap_Kd floor-map.exr\nillum 1\n"
            "newmtl texgloss\nKd 0.8 0.8 0.8\nKs 0.4 0.4 0.4\nNs 80\nillum 2\n"
            "map_Kd floor-map.exr\nmap_Ks -s 2 2 floor-map.exr\nmap_Ns -imfchan g floor-map.exr\n");
  dir.write("textured-floor.obj",
            "mtllib textured.mtl\nv -4 0 -4\nv 0 0 -4\nv 4 0 -4\nv -4 0 4\nv 0 0 4\nv 4 0 4\n"
            "vt 0 0\nvt 1.5 0\nvt 3 0\nvt 0 3\nvt 1.5 3\nvt 3 3\n"
            "usemtl tex\nf 1/1 4/4 5/5 2/2\nusemtl texgloss\nf 2/2 5/5 6/6 3/3\n");
  dir.write("textured.toml",
            "obj = \"textured-floor.obj\"\n[camera]\ntype = \"perspective\"\n"
            "from = [0.5, 3.0, 4.5]\nto = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov = 60\n"
            "[environment]\nmap = \"sky.exr\"\nintensity = 2\n");
  dir.write("mapped.toml",
            "obj = \"strip.obj\"\n[environment]\nmap = \"sky.exr\"\nrotation = 40\n");
  std::vector<std::string> scenes;
  for (const char* name : {"cornell-box", "cornell-spheres", "six-material-cube"})
    scenes.push_back(std::string(ILLUM_SOURCE_DIR) + "/scenes/" + name + "/" + name + ".toml");
  scenes.push_back(dir.file("mapped.toml"));
  scenes.push_back(dir.file("lit-by-map.toml"));
  scenes.push_back(dir.file("strip.obj"));
  scenes.push_back(dir.file("textured.toml"));
  // The Cornell box also with --clamp-indirect at a limit that clamps: the kernel applies it as
  // the general path does (before, clamped renders left the kernel, and a limit no sample
  // reaches changed the bits).
  const std::string clampedScene = scenes.front();
  scenes.push_back(clampedScene);
  double unclampedSum = 0;
  for (size_t s = 0; s < scenes.size(); ++s) {
    const std::string& scene = scenes[s];
    const float clamp = s + 1 == scenes.size() ? 0.05f : 0.0f;
    const std::string name = scene + (clamp > 0 ? " clamped" : "");
    const bool textured = scene == dir.file("textured.toml");
    auto render = [&](bool kernel, size_t* kernelMaterials) {
      Diagnostics diagnostics;
      PreparedScene prepared;
      prepared.description = loadSceneDescription(
          scene, {"render.width=48", "render.height=40", "render.spp=16", "render.threads=2"});
      loadPreparedScene(prepared, {}, diagnostics);
      buildRender(prepared, diagnostics);
      std::vector<uint8_t>& k = prepared.renderScene->diffuseKernel;
      std::vector<uint8_t>& tk = prepared.renderScene->texturedKernel;
      *kernelMaterials = size_t(std::count(k.begin(), k.end(), uint8_t(1))) +
                         size_t(std::count(tk.begin(), tk.end(), uint8_t(1)));
      if (textured) {
        EXPECT_EQ(std::count(tk.begin(), tk.end(), uint8_t(1)), 2) << "both textured floors";
        EXPECT_TRUE(prepared.renderScene->kernelGloss);
      }
      if (scene == dir.file("strip.obj")) {
        EXPECT_GT(prepared.renderScene->lights.size(), 8u);
      }
      if (scene == dir.file("mapped.toml") || scene == dir.file("lit-by-map.toml")) {
        EXPECT_FALSE(prepared.renderScene->lights.environment().isUniform());
      }
      if (scene == dir.file("lit-by-map.toml")) {  // both two-lobe materials take the kernel
        const RenderScene& rs = *prepared.renderScene;
        size_t gloss = 0;
        for (size_t m = 0; m < k.size(); ++m) gloss += k[m] && rs.kernelMaterials[m].gloss;
        EXPECT_EQ(gloss, 2u);
      }
      if (!kernel) k.clear(), tk.clear();  // every hit takes the general path
      RenderSettings settings = renderSettings(prepared.description.render);
      settings.clampIndirect = clamp;
      if (textured) settings.aovMask = aovBit(Aov::Albedo) | aovBit(Aov::Normal);
      return renderFilm(*prepared.renderScene, settings, nullptr, nullptr)
          .resolve(settings.aovMask);
    };
    size_t withKernel = 0, ignored = 0;
    const FilmImage imageA = render(true, &withKernel), imageB = render(false, &ignored);
    const ImageRGBA &a = imageA.rgba, &b = imageB.rgba;
    // The AOVs the kernel's hits record are the general path's.
    ASSERT_EQ(imageA.planes.size(), imageB.planes.size());
    for (size_t p = 0; p < imageA.planes.size(); ++p) {
      const std::vector<float>&x = imageA.planes[p].values, &y = imageB.planes[p].values;
      ASSERT_EQ(x.size(), y.size());
      size_t differ = 0;
      for (size_t i = 0; i < x.size(); ++i) differ += std::fabs(x[i] - y[i]) > 1e-4f;
      EXPECT_LT(double(differ), 0.01 * double(x.size())) << name << " " << imageA.planes[p].name;
    }
    if (textured) {
      EXPECT_EQ(imageA.planes.size(), 6u) << "albedo and normal";
    }
    ASSERT_GT(withKernel, 0u) << name << ": no material takes the kernel, nothing is compared";
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    double sum = 0, diff = 0;
    size_t far = 0, values = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
      if (i % 4 == 3) continue;  // alpha
      const double x = a.pixels[i], y = b.pixels[i];
      sum += std::fabs(x);
      diff += std::fabs(x - y);
      far += std::fabs(x - y) > 1e-3 * std::max(1.0, std::fabs(x));
      ++values;
    }
    EXPECT_GT(sum, 0.0) << name;
    EXPECT_LT(diff, 1e-5 * sum) << name << ": mean difference " << diff / double(values);
    EXPECT_LT(double(far), 0.01 * double(values)) << name << ": " << far << " of " << values;
    // The clamp acts: it takes energy off the Cornell box's indirect light.
    if (s == 0) unclampedSum = sum;
    if (clamp > 0) {
      EXPECT_LT(sum, 0.98 * unclampedSum) << name;
    }
  }
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// The matte lanes (integrators/matte_kernel.h) give passMatte's bits: a shadow-matte floor
// with a box standing on it, under an emissive quad, a uniform sky (whose lanes fall back to
// passMatte), an environment map, and the map with the quad; rendered with the lanes and with
// every matte hit through passMatte.
TEST(Determinism, MatteLanesGivePassMattesBits) {
  testing::TempDir dir("matte-lanes");
  dir.write("m.obj",
            "mtllib m.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\n"
            "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 1 -0.5\nv -0.5 1 -0.5\n"
            "v -1 3 -1\nv 1 3 -1\nv 1 3 1\nv -1 3 1\n"
            "usemtl ground\nf 1 4 3 2\nusemtl box\nf 5 6 7 8\nusemtl light\nf 9 10 11 12\n");
  dir.write("m.mtl",
            "newmtl ground\nKd 0.8 0.8 0.8\nillum 10\nnewmtl box\nKd 0.5 0.4 0.3\nillum 1\n"
            "newmtl light\nKd 0 0 0\nKe 5 5 5\nillum 0\n");
  dir.write("bare.obj",
            "mtllib m.mtl\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\n"
            "v -0.5 0 -0.5\nv 0.5 0 -0.5\nv 0.5 1 -0.5\nv -0.5 1 -0.5\n"
            "usemtl ground\nf 1 4 3 2\nusemtl box\nf 5 6 7 8\n");
  writeSky(dir.file("sky.exr"), [](int x, int y) {
    const float v = x > 20 && x < 30 && y > 4 && y < 10 ? 25.0f : 0.3f + 0.01f * float(y);
    return Vec3f(v, 0.8f * v, 0.6f * v + 0.1f);
  });
  const std::string camera = "[camera]\nfrom = [0.5, 2.0, 5.0]\nto = [0.0, 0.5, 0.0]\nfov = 45\n";
  dir.write("quad.toml", "obj = \"m.obj\"\n" + camera);
  dir.write("uniform.toml",
            "obj = \"m.obj\"\n" + camera + "[environment]\ncolor = [0.3, 0.3, 0.4]\n");
  dir.write("map.toml", "obj = \"bare.obj\"\n" + camera + "[environment]\nmap = \"sky.exr\"\n");
  dir.write("map-quad.toml",
            "obj = \"m.obj\"\n" + camera + "[environment]\nmap = \"sky.exr\"\nrotation = 70\n");
  for (const char* name : {"quad.toml", "uniform.toml", "map.toml", "map-quad.toml"}) {
    auto render = [&](bool lanes) {
      Diagnostics diagnostics;
      PreparedScene prepared;
      prepared.description = loadSceneDescription(
          dir.file(name),
          {"render.width=48", "render.height=40", "render.spp=8", "render.threads=2"});
      loadPreparedScene(prepared, {}, diagnostics);
      buildRender(prepared, diagnostics);
      EXPECT_TRUE(prepared.renderScene->laneLights) << name;
      prepared.renderScene->laneLights = lanes;
      return renderImage(*prepared.renderScene, renderSettings(prepared.description.render),
                         nullptr, nullptr);
    };
    const ImageRGBA a = render(true), b = render(false);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)))
        << name;
    // The matte's shadow is there: alpha strictly between 0 and 1 somewhere on the floor.
    size_t partial = 0;
    for (size_t i = 3; i < a.pixels.size(); i += 4) partial += a.pixels[i] > 0 && a.pixels[i] < 1;
    EXPECT_GT(partial, 20u) << name;
  }
}

}  // namespace
}  // namespace illum
