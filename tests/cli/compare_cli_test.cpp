// `illum compare` as a user runs it: idiff's exit codes, ꟻLIP, the statistical test on real
// renders, folders, --json and --junit (parsed with expat).
#include <ImfRgbaFile.h>
#include <expat.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "film/exr_io.h"
#include "film/magma.h"
#include "imaging/imaging.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

struct CompareRun {
  int code = -1;
  std::string output;  // stdout and stderr
};

CompareRun illum(const std::string& args, const fs::path& cwd) {
  const std::string cmd =
      "cd '" + cwd.string() + "' && '" + std::string(ILLUM_BINARY) + "' " + args + " 2>&1";
  CompareRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ImageRGBA constant(int w, int h, float v) {
  ImageRGBA im(w, h);
  for (size_t i = 0; i < im.pixels.size(); ++i) im.pixels[i] = (i % 4 == 3) ? 1.0f : v;
  return im;
}

// A gradient with some structure, so that ꟻLIP sees edges.
ImageRGBA gradient(int w, int h, float scale = 1.0f) {
  ImageRGBA im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.at(x, y);
      p[0] = scale * (0.1f + 0.8f * float(x) / float(w));
      p[1] = scale * (0.2f + 0.6f * float(y) / float(h));
      p[2] = scale * (((x / 4 + y / 4) % 2) ? 0.7f : 0.3f);
      p[3] = 1.0f;
    }
  return im;
}

void write(const fs::path& p, const ImageRGBA& im) { ASSERT_EQ(writeExr(p, im, {}), ""); }

double jsonNumber(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([-+0-9.eE]+)"))) return NAN;
  return std::stod(m[1]);
}

TEST(CompareCli, IdiffThresholdsAndExitCodes) {
  TempDir dir;
  write(dir.path() / "a.exr", constant(8, 8, 0.5f));
  ImageRGBA shifted = constant(8, 8, 0.51f);  // uniform shift of 0.01
  write(dir.path() / "shift.exr", shifted);
  ImageRGBA onePixel = constant(8, 8, 0.5f);
  onePixel.at(3, 4)[1] = 0.9f;
  write(dir.path() / "pixel.exr", onePixel);
  write(dir.path() / "small.exr", constant(4, 8, 0.5f));

  EXPECT_EQ(illum("compare a.exr a.exr", dir.path()).code, 0);  // identical
  // A uniform shift below --fail passes (and warns under a smaller --warn).
  EXPECT_EQ(illum("compare a.exr shift.exr --fail 0.02 --warn 0.02", dir.path()).code, 0);
  EXPECT_EQ(illum("compare a.exr shift.exr --fail 0.02 --warn 0.005", dir.path()).code, 1);
  // One pixel over --hardfail fails though --failpercent allows it.
  const CompareRun hard = illum(
      "compare a.exr pixel.exr --fail 0.1 --failpercent 5 --warn 1 --hardfail 0.3", dir.path());
  EXPECT_EQ(hard.code, 2) << hard.output;
  // idiff's report line: the reference's values first.
  EXPECT_NE(hard.output.find("Max error  = 0.4 @ (3, 4, G)  values are 0.5, 0.5, 0.5, 1 vs 0.5, "
                             "0.9, 0.5, 1"),
            std::string::npos)
      << hard.output;
  EXPECT_EQ(illum("compare a.exr pixel.exr --fail 0.1 --failpercent 5 --warn 1 --hardfail 0.5",
                  dir.path())
                .code,
            0);
  EXPECT_EQ(illum("compare a.exr pixel.exr --allowfailures 1 --hardfail 0.3", dir.path()).code, 0);
  EXPECT_EQ(illum("compare a.exr pixel.exr --failrelative 0.9 --warn 1", dir.path()).code, 0);
  EXPECT_EQ(illum("compare a.exr small.exr", dir.path()).code, 3);    // sizes differ
  EXPECT_EQ(illum("compare a.exr missing.exr", dir.path()).code, 4);  // missing file
  EXPECT_EQ(illum("compare missing.exr a.exr", dir.path()).code, 4);
  // A threshold that is not a number is a usage error, never a pass: "--fail nan" used to let
  // every pixel through (NaN compares false).
  for (const char* flag : {"--fail nan", "--warn nan --fail 1", "--failpercent 101",
                           "--hardfail -1", "--flip-ppd 0", "--alpha nan"}) {
    const CompareRun r = illum(std::string("compare a.exr pixel.exr ") + flag, dir.path());
    EXPECT_EQ(r.code, 1) << flag << "\n" << r.output;
    EXPECT_NE(r.output.find("is not a"), std::string::npos) << flag << "\n" << r.output;
  }
  EXPECT_EQ(illum("compare a.exr pixel.exr --fail 0.5 --warn 0.5 --hardfail inf", dir.path()).code,
            0);

  // --diff: signed reference - test by default, --abs and --scale as idiff.
  ASSERT_EQ(illum("compare pixel.exr a.exr --diff d.exr --scale 2 -q", dir.path()).code, 2);
  ImageRGBA d;
  ASSERT_EQ(readExr(dir.path() / "d.exr", d), "");
  EXPECT_NEAR(d.at(3, 4)[1], 0.8f, 1e-6f);
  ASSERT_EQ(illum("compare a.exr pixel.exr --diff d.exr --abs -q", dir.path()).code, 2);
  ASSERT_EQ(readExr(dir.path() / "d.exr", d), "");
  EXPECT_NEAR(d.at(3, 4)[1], 0.4f, 1e-6f);

  // --diff d.png: a heat map, not data under a PNG name. Equal pixels are magma's black, the
  // largest difference its brightest, half of it the middle of the map.
  ImageRGBA twoPixels = constant(8, 8, 0.5f);
  twoPixels.at(3, 4)[1] = 0.9f;  // 0.4
  twoPixels.at(5, 1)[0] = 0.3f;  // 0.2
  write(dir.path() / "two.exr", twoPixels);
  ASSERT_EQ(illum("compare a.exr two.exr --diff heat.png -q", dir.path()).code, 2);
  std::ifstream png(dir.path() / "heat.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  ImageRGBA heat;
  ASSERT_EQ(readImage(dir.path() / "heat.png", heat), "");
  ASSERT_EQ(heat.width, 8);
  auto near = [](const float* got, const float* want) {
    for (int k = 0; k < 3; ++k)
      if (std::fabs(got[k] - want[k]) > 1.5f / 255) return false;
    return true;
  };
  EXPECT_TRUE(near(heat.at(0, 0), magmaColor(0.0f)));
  EXPECT_TRUE(near(heat.at(3, 4), magmaColor(1.0f)));
  EXPECT_TRUE(near(heat.at(5, 1), magmaColor(0.5f)));
  EXPECT_FALSE(near(heat.at(5, 1), heat.at(3, 4)));
}

// An image with the variance layer --statistical tests against: 0.5 everywhere, variance 1e-4.
FilmImage withVariance(int w, int h) {
  FilmImage f;
  f.region = {0, 0, w, h};
  f.rgba = constant(w, h, 0.5f);
  for (const char* name : {"variance.R", "variance.G", "variance.B"})
    f.planes.push_back({name, std::vector<float>(size_t(w) * size_t(h), 1e-4f)});
  return f;
}

TEST(CompareCli, InfinityFailsInEveryModeAndIsCounted) {
  // +Inf in both images used to count as equal: PASS, exit 0, "nonfinite_pixels": 0.
  TempDir dir;
  const float inf = std::numeric_limits<float>::infinity();
  ImageRGBA plus = constant(16, 16, 0.5f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) plus.at(x, y)[0] = inf;  // oiiotool's constant:color=inf,0,0,1
  write(dir.path() / "plus.exr", plus);
  ImageRGBA minus = constant(16, 16, 0.5f);
  minus.at(2, 3)[2] = -inf;
  minus.at(7, 1)[3] = -inf;  // in alpha
  write(dir.path() / "minus.exr", minus);
  write(dir.path() / "plain.exr", constant(16, 16, 0.5f));
  FilmImage variance = withVariance(16, 16);
  ASSERT_EQ(writeExr(dir.path() / "var.exr", variance, 16, 16, {}), "");
  variance.planes[1].values[5] = inf;  // only in the reference's variance.G
  ASSERT_EQ(writeExr(dir.path() / "var-inf.exr", variance, 16, 16, {}), "");
  write(dir.path() / "ref/sub/x.exr", plus);
  write(dir.path() / "new/sub/x.exr", plus);

  const struct {
    const char* args;
    double nonFinite;
  } cases[] = {
      {"plus.exr plus.exr", 256},
      {"minus.exr minus.exr", 2},
      {"plain.exr minus.exr", 2},
      {"plus.exr plus.exr --fail 10 --failpercent 100 --warn 10 --warnpercent 100", 256},
      {"plus.exr plus.exr --flip", 256},
      {"plus.exr plus.exr --flip-fail 1", 256},
      {"var.exr plus.exr --statistical", 256},
      {"var-inf.exr plain.exr --statistical", 1},                     // the variance layer
      {"var.exr plain.exr --statistical --reference2 minus.exr", 1},  // its B (its A is not read)
      {"ref new", 256},                                               // folders
  };
  for (const auto& c : cases) {
    const CompareRun r = illum(std::string("compare ") + c.args + " --json out.json", dir.path());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    const std::string json = readText(dir.path() / "out.json");
    EXPECT_EQ(jsonNumber(json, "nonfinite_pixels"), c.nonFinite) << c.args << "\n" << json;
    EXPECT_NE(
        r.output.find(fmt::format("{} pixels with NaN or Inf (always a failure)", c.nonFinite)),
        std::string::npos)
        << c.args << "\n"
        << r.output;
  }
}

TEST(CompareCli, EveryLayerAndChannelsFlag) {
  TempDir dir;
  FilmImage a;
  a.region = {0, 0, 4, 4};
  a.rgba = constant(4, 4, 0.5f);
  a.planes.push_back({"albedo.R", std::vector<float>(16, 0.3f)});
  FilmImage b = a;
  b.planes[0].values[5] = 0.6f;
  ASSERT_EQ(writeExr(dir.path() / "a.exr", a, 4, 4, {}), "");
  ASSERT_EQ(writeExr(dir.path() / "b.exr", b, 4, 4, {}), "");
  const CompareRun all = illum("compare a.exr b.exr", dir.path());
  EXPECT_EQ(all.code, 2) << all.output;
  EXPECT_NE(all.output.find("albedo.R"), std::string::npos) << all.output;
  EXPECT_EQ(illum("compare a.exr b.exr --channels R,G,B,A", dir.path()).code, 0);
  EXPECT_EQ(illum("compare a.exr b.exr --channels R,N.X", dir.path()).code, 3);
}

// An EXR with R, G and B only (illum's writer always adds A).
void writeRgbExr(const fs::path& path, int w, int h, float value) {
  const std::vector<Imf::Rgba> pixels(size_t(w) * size_t(h), Imf::Rgba(value, value, value, 1));
  Imf::RgbaOutputFile out(path.c_str(), w, h, Imf::WRITE_RGB);
  out.setFrameBuffer(pixels.data(), 1, size_t(w));
  out.writePixels(h);
}

TEST(CompareCli, AlphaInOnlyOneImageIsNotComparableWhateverTheFormats) {
  // An RGB PNG against an RGBA EXR used to be given an invented opaque A (and passed), while an
  // EXR lacking any other channel was NOT COMPARABLE. Now alpha is a channel like the others.
  TempDir dir;
  write(dir.path() / "rgba.exr", constant(8, 8, 0.5f));
  writeRgbExr(dir.path() / "rgb.exr", 8, 8, 0.5f);
  PreviewRequest raw;
  raw.view = "Raw";
  raw.alpha = false;
  ASSERT_EQ(writePreviewImage(dir.path() / "rgb.png", constant(8, 8, 0.5f), raw), "");
  raw.alpha = true;
  ASSERT_EQ(writePreviewImage(dir.path() / "rgba.png", constant(8, 8, 0.5f), raw), "");

  for (const char* test : {"rgb.exr", "rgb.png"}) {
    const CompareRun r =
        illum(fmt::format("compare rgba.exr {} --json out.json", test), dir.path());
    EXPECT_EQ(r.code, 3) << test << "\n" << r.output;
    EXPECT_NE(r.output.find("channels differ: only the reference has A (--channels R,G,B "
                            "compares the ones both have)"),
              std::string::npos)
        << test << "\n"
        << r.output;
    EXPECT_NE(readText(dir.path() / "out.json").find("\"outcome\": \"NOT COMPARABLE\""),
              std::string::npos);
    const CompareRun back = illum(fmt::format("compare {} rgba.exr", test), dir.path());
    EXPECT_EQ(back.code, 3) << test << "\n" << back.output;
    EXPECT_NE(back.output.find("only the test has A"), std::string::npos) << back.output;
  }
  // The colour alone, when that is what is meant (the PNG holds 128/255, not 0.5).
  EXPECT_EQ(illum("compare rgba.exr rgb.exr --channels R,G,B", dir.path()).code, 0);
  EXPECT_EQ(
      illum("compare rgba.exr rgb.png --channels R,G,B --fail 0.01 --warn 0.01", dir.path()).code,
      0);
  // Both with alpha, or both without: compared as they are.
  EXPECT_EQ(illum("compare rgba.exr rgba.png --fail 0.01 --warn 0.01", dir.path()).code, 0);
  EXPECT_EQ(illum("compare rgb.exr rgb.png --fail 0.01 --warn 0.01", dir.path()).code, 0);
}

TEST(CompareCli, FlipOfAnImageWithItselfIsZeroAndRisesWithTheError) {
  TempDir dir;
  write(dir.path() / "ref.exr", gradient(48, 32));
  write(dir.path() / "near.exr", gradient(48, 32, 1.02f));
  write(dir.path() / "far.exr", gradient(48, 32, 1.3f));
  const CompareRun self = illum("compare ref.exr ref.exr --flip --json self.json", dir.path());
  ASSERT_EQ(self.code, 0) << self.output;
  EXPECT_NE(self.output.find("HDR-FLIP"), std::string::npos) << self.output;
  const std::string selfJson = readText(dir.path() / "self.json");
  EXPECT_EQ(jsonNumber(selfJson, "mean"), 0.0) << selfJson;
  ASSERT_EQ(illum("compare ref.exr near.exr --flip --json near.json -q", dir.path()).code, 2);
  ASSERT_EQ(illum("compare ref.exr far.exr --flip --json far.json -q", dir.path()).code, 2);
  const double near = jsonNumber(readText(dir.path() / "near.json"), "mean");
  const double far = jsonNumber(readText(dir.path() / "far.json"), "mean");
  EXPECT_GT(near, 0.0);
  EXPECT_GT(far, near);
  // --flip-fail decides on the mean; thresholds wide open.
  const std::string open = " --fail 10 --warn 10";
  EXPECT_EQ(illum("compare ref.exr near.exr --flip-fail 0.5" + open, dir.path()).code, 0);
  EXPECT_EQ(illum(fmt::format("compare ref.exr far.exr --flip-fail {}", 0.5 * (near + far)) + open,
                  dir.path())
                .code,
            2);
  // The magma map.
  ASSERT_EQ(illum("compare ref.exr far.exr -q --flip-map map.png" + open, dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "map.png"));
}

// A 64x64 view of a wall whose top-left quarter is its own material, in a closed grey room lit
// by a small sphere: at 32 spp a pixel's noise is about 10 % (indirect light).
void writeRoom(const TempDir& dir, const std::string& sub, const std::string& quarterKd) {
  dir.write(sub + "/room.obj",
            "mtllib room.mtl\n"
            "v -1 -1 -1\nv 0 -1 -1\nv 1 -1 -1\nv -1 0 -1\nv 0 0 -1\nv 1 0 -1\nv -1 1 -1\n"
            "v 0 1 -1\nv 1 1 -1\nv -1 -1 1.2\nv 1 -1 1.2\nv -1 1 1.2\nv 1 1 1.2\n"
            "usemtl quarter\nf 4 5 8 7\n"
            "usemtl wall\nf 1 2 5 4\nf 2 3 6 5\nf 5 6 9 8\n"
            "usemtl room\nf 1 10 12 7\nf 3 9 13 11\nf 1 3 11 10\nf 7 12 13 9\nf 10 11 13 12\n");
  dir.write(sub + "/room.mtl", "newmtl quarter\nKd " + quarterKd +
                                   "\nnewmtl wall\nKd 0.6 0.6 0.6\nnewmtl room\nKd 0.5 0.5 0.5\n");
  dir.write(sub + "/room.toml",
            "obj = \"room.obj\"\n[camera]\nfrom = [0.0, 0.0, 1.0]\nto = [0.0, 0.0, -1.0]\n"
            "fov = 50.0\n[render]\nwidth = 64\nheight = 64\nspp = 32\n"
            "[[light]]\ntype = \"sphere\"\nposition = [0.0, 0.7, 0.3]\nradius = 0.1\n"
            "intensity = 30.0\n");
}

TEST(CompareCli, StatisticalTestPassesANewSeedAndCatchesAThreePercentChange) {
  TempDir dir;
  writeRoom(dir, "base", "0.6 0.6 0.6");
  writeRoom(dir, "changed", "0.618 0.618 0.618");  // Kd + 3 % on a quarter of the image
  for (const char* cmd : {"render base/room.toml -o ref.exr --seed 1 --aov variance -q",
                          "render base/room.toml -o ref2.exr --seed 3 -q",
                          "render base/room.toml -o fresh.exr --seed 2 --aov variance -q",
                          "render base/room.toml -o fresh-plain.exr --seed 2 -q",
                          "render changed/room.toml -o changed.exr --seed 2 --aov variance -q",
                          "render changed/room.toml -o changed-plain.exr --seed 2 -q"})
    ASSERT_EQ(illum(cmd, dir.path()).code, 0) << cmd;

  const CompareRun fresh =
      illum("compare ref.exr fresh.exr --statistical --json fresh.json", dir.path());
  EXPECT_EQ(fresh.code, 0) << fresh.output;
  // The premise: a single pixel's noise is larger than the 3 % change.
  const std::string freshJson = readText(dir.path() / "fresh.json");
  EXPECT_GT(jsonNumber(freshJson, "median_relative_noise"), 0.03) << freshJson;
  EXPECT_NE(fresh.output.find("p-value histogram"), std::string::npos);

  const CompareRun changed = illum(
      "compare ref.exr changed.exr --statistical --json changed.json "
      "--stat-map failing.png",
      dir.path());
  EXPECT_EQ(changed.code, 2) << changed.output;
  EXPECT_TRUE(fs::exists(dir.path() / "failing.png"));
  // The per-pixel test alone passes: its line says so; a block scale fails.
  std::smatch m;
  const std::string out = changed.output;
  ASSERT_TRUE(std::regex_search(out, m,
                                std::regex("per pixel: +([0-9]+) of 4096 failed \\(allowed "
                                           "([0-9]+)\\)")))
      << out;
  EXPECT_LE(std::stoi(m[1]), std::stoi(m[2])) << out;
  EXPECT_NE(out.find("blocks of 32 pixels failed"), std::string::npos) << out;

  // Tests without their own variance layer, and a reference given as a pair of renders.
  EXPECT_EQ(illum("compare ref.exr fresh-plain.exr --statistical -q", dir.path()).code, 0);
  EXPECT_EQ(illum("compare ref.exr changed-plain.exr --statistical -q", dir.path()).code, 2);
  EXPECT_EQ(
      illum("compare ref.exr fresh.exr --statistical --reference2 ref2.exr -q", dir.path()).code,
      0);
  EXPECT_EQ(
      illum("compare ref.exr changed.exr --statistical --reference2 ref2.exr -q", dir.path()).code,
      2);
  // No variance to test against: not comparable.
  EXPECT_EQ(illum("compare ref2.exr fresh.exr --statistical -q", dir.path()).code, 3);
}

// At few samples per pixel a pixel's own variance estimate is often 0 where a rare bright path
// was drawn by none of its samples (the Cornell box's dark corners at 16 spp): unchanged
// scenes failed 10 of 10 against a 256 spp reference with variance layers, and about half
// against a pair of 16 spp renders. The test's variance is now at least the reference's
// (scaled by the spp), and a pair's estimate pools the test in; real changes still fail.
TEST(CompareCli, StatisticalTestKeepsItsFalseFailureRateAtFewSamples) {
  TempDir dir;
  const std::string box = std::string(ILLUM_SOURCE_DIR) + "/scenes/cornell-box/";
  for (const char* f : {"cornell-box.toml", "cornell-box.obj", "cornell-box.mtl"}) {
    std::ifstream in(box + f);
    std::stringstream text;
    text << in.rdbuf();
    dir.write(std::string("base/") + f, text.str());
    std::string changed = text.str();
    // The white walls, floor and ceiling 4 % darker.
    const size_t at = changed.find("Kd 0.725 0.71 0.68");
    if (at != std::string::npos) changed.replace(at, 18, "Kd 0.696 0.682 0.653");
    dir.write(std::string("changed/") + f, changed);
  }
  const std::string common = " --res 48x48 -q --no-preview";
  ASSERT_EQ(
      illum("render base/cornell-box.toml -o ref.exr --spp 256 --seed 7 --aov variance" + common,
            dir.path())
          .code,
      0);
  for (int seed : {21, 22})
    ASSERT_EQ(illum(fmt::format("render base/cornell-box.toml -o pair{}.exr --spp 16 --seed {}",
                                seed, seed) +
                        common,
                    dir.path())
                  .code,
              0);
  int layerFailures = 0, pairFailures = 0;
  for (int seed = 11; seed < 17; ++seed) {
    ASSERT_EQ(illum(fmt::format("render base/cornell-box.toml -o t.exr --spp 16 --seed {} --aov "
                                "variance",
                                seed) +
                        common,
                    dir.path())
                  .code,
              0);
    layerFailures += illum("compare ref.exr t.exr --statistical -q", dir.path()).code != 0;
    ASSERT_EQ(illum(fmt::format("render base/cornell-box.toml -o p.exr --spp 16 --seed {}", seed) +
                        common,
                    dir.path())
                  .code,
              0);
    pairFailures +=
        illum("compare pair21.exr p.exr --reference2 pair22.exr --statistical -q", dir.path())
            .code != 0;
  }
  // (alpha 0.01 per comparison: one false failure in six is already unlikely.)
  EXPECT_LE(layerFailures, 1);
  EXPECT_LE(pairFailures, 1);

  ASSERT_EQ(
      illum("render changed/cornell-box.toml -o c.exr --spp 16 --seed 31 --aov variance" + common,
            dir.path())
          .code,
      0);
  EXPECT_EQ(illum("compare ref.exr c.exr --statistical -q", dir.path()).code, 2);
  ASSERT_EQ(
      illum("render changed/cornell-box.toml -o cp.exr --spp 16 --seed 32" + common, dir.path())
          .code,
      0);
  EXPECT_EQ(
      illum("compare pair21.exr cp.exr --reference2 pair22.exr --statistical -q", dir.path()).code,
      2);
}

// expat handlers collecting testcases and where their failures/errors are.
struct Junit {
  int suites = 0, cases = 0;
  std::map<std::string, std::string> verdict;  // testcase name -> "pass", "failure", "error"
  std::string current;
};

void XMLCALL startElement(void* data, const XML_Char* name, const XML_Char** attrs) {
  auto* j = static_cast<Junit*>(data);
  const std::string n = name;
  if (n == "testsuite") ++j->suites;
  if (n == "testcase") {
    ++j->cases;
    for (int i = 0; attrs[i]; i += 2)
      if (std::string(attrs[i]) == "name") j->current = attrs[i + 1];
    j->verdict[j->current] = "pass";
  }
  if (n == "failure" || n == "error") j->verdict[j->current] = n;
}
void XMLCALL endElement(void*, const XML_Char*) {}

TEST(CompareCli, FoldersFileByFileWithJunitAndJson) {
  TempDir dir;
  write(dir.path() / "ref/a.exr", constant(8, 8, 0.5f));
  write(dir.path() / "ref/sub/b.exr", constant(8, 8, 0.5f));
  write(dir.path() / "ref/c.exr", constant(8, 8, 0.5f));
  write(dir.path() / "new/a.exr", constant(8, 8, 0.5f));      // passes
  write(dir.path() / "new/sub/b.exr", constant(8, 8, 0.7f));  // fails
  write(dir.path() / "new/c.exr", constant(4, 8, 0.5f));      // not comparable
  const CompareRun r = illum("compare ref new --junit out.xml --json out.json", dir.path());
  EXPECT_EQ(r.code, 3) << r.output;  // the worst case
  EXPECT_NE(r.output.find("3 files: 1 passed, 0 warned, 1 failed, 1 not comparable"),
            std::string::npos)
      << r.output;

  const std::string xml = readText(dir.path() / "out.xml");
  Junit j;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &j);
  XML_SetElementHandler(parser, startElement, endElement);
  ASSERT_EQ(XML_Parse(parser, xml.data(), int(xml.size()), 1), XML_STATUS_OK)
      << XML_ErrorString(XML_GetErrorCode(parser)) << "\n"
      << xml;
  XML_ParserFree(parser);
  EXPECT_EQ(j.suites, 1);
  EXPECT_EQ(j.cases, 3);
  EXPECT_EQ(j.verdict["a.exr"], "pass");
  EXPECT_EQ(j.verdict["sub/b.exr"], "failure");
  EXPECT_EQ(j.verdict["c.exr"], "error");

  const std::string json = readText(dir.path() / "out.json");
  EXPECT_NE(json.find("\"exit_code\": 3"), std::string::npos) << json;
  EXPECT_NE(json.find("\"name\": \"sub/b.exr\""), std::string::npos) << json;
  EXPECT_NEAR(jsonNumber(json, "mean_error"), 0.0, 1e-12);  // a.exr, the first case

  // A missing test file is unreadable; a folder as TEST means the same name in it.
  fs::remove(dir.path() / "new/a.exr");
  EXPECT_EQ(illum("compare ref/c.exr ref -q", dir.path()).code, 0);
  const CompareRun missing = illum("compare ref new -q --junit out.xml", dir.path());
  EXPECT_EQ(missing.code, 4);
  EXPECT_NE(readText(dir.path() / "out.xml").find("missing in the test folder"), std::string::npos);
  // --json - writes the JSON alone on stdout.
  const std::string cmd = "cd '" + dir.path().string() + "' && '" + ILLUM_BINARY +
                          "' compare ref/c.exr ref/c.exr --json - 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string stdoutText;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) stdoutText.append(buf, n);
  pclose(p);
  EXPECT_EQ(stdoutText.rfind("{\"version\": 1", 0), 0u) << stdoutText;
}

TEST(CompareCli, AnOutputThatWouldReplaceAnInputOrAnotherOutputIsRefused) {
  // --diff a.exr used to write the difference over the reference.
  TempDir dir;
  write(dir.path() / "a.exr", constant(8, 8, 0.5f));
  write(dir.path() / "b.exr", constant(8, 8, 0.6f));
  write(dir.path() / "var.exr", constant(8, 8, 0.5f));
  fs::create_directory(dir.path() / "sub");
  fs::create_symlink("a.exr", dir.path() / "link.exr");
  fs::create_hard_link(dir.path() / "b.exr", dir.path() / "hard.exr");
  write(dir.path() / "ref/x.exr", constant(8, 8, 0.5f));
  write(dir.path() / "ref/y.exr", constant(8, 8, 0.5f));
  write(dir.path() / "new/x.exr", constant(8, 8, 0.6f));
  write(dir.path() / "new/y.exr", constant(8, 8, 0.5f));
  const std::string before = readText(dir.path() / "a.exr") + readText(dir.path() / "b.exr") +
                             readText(dir.path() / "ref/x.exr") +
                             readText(dir.path() / "new/x.exr");

  const struct {
    const char* args;
    const char* message;
  } cases[] = {
      {"a.exr b.exr --diff a.exr", "--diff a.exr is the reference image itself"},
      {"a.exr b.exr --diff ./b.exr", "--diff ./b.exr is the test image itself"},
      {"a.exr b.exr --json a.exr", "--json a.exr is the reference image itself"},
      {"a.exr b.exr --junit sub/../b.exr", "--junit sub/../b.exr is the test image itself"},
      {"a.exr b.exr --flip-map missing/../a.exr",
       "--flip-map missing/../a.exr is the reference image itself"},
      {"a.exr b.exr --diff link.exr", "--diff link.exr is the reference image itself"},
      {"a.exr b.exr --diff hard.exr", "--diff hard.exr is the test image itself"},
      {"a.exr b.exr --flip-map sub", nullptr},  // a folder: the writer fails, no overwrite
      {"a.exr sub/.. --diff a.exr", "--diff a.exr is the reference image itself"},
      {"var.exr b.exr --statistical --reference2 a.exr --stat-map a.exr",
       "--stat-map a.exr is the --reference2 image itself"},
      {"a.exr b.exr --diff x.png --flip-map ./x.png",
       "--diff x.png and --flip-map ./x.png name the same file"},
      {"a.exr b.exr --json r.txt --junit r.txt",
       "--json r.txt and --junit r.txt name the same file"},
      {"ref new --diff ref",
       "--diff ref would write ref/x.exr, which is an image of the reference folder"},
      {"ref new --diff ./new/", "which is an image of the test folder"},
      {"ref new --json new/x.exr", "--json new/x.exr is an image of the test folder"},
      {"ref new --diff out --json out/x.exr", "--diff out and --json out/x.exr would both write"},
  };
  for (const auto& c : cases) {
    const CompareRun r = illum(std::string("compare ") + c.args, dir.path());
    if (!c.message) {
      EXPECT_NE(r.code, 1) << c.args << "\n" << r.output;
      continue;
    }
    EXPECT_EQ(r.code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Comparing"), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(readText(dir.path() / "a.exr") + readText(dir.path() / "b.exr") +
                readText(dir.path() / "ref/x.exr") + readText(dir.path() / "new/x.exr"),
            before);
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
  EXPECT_FALSE(fs::exists(dir.path() / "r.txt"));
  // y.exr and y.png (an EXR under that name, read by its content) would both give out/y.exr.
  for (const char* folder : {"ref", "new"})
    write(dir.path() / folder / "y.png", constant(8, 8, 0.5f));
  const CompareRun twice = illum("compare ref new --diff out", dir.path());
  EXPECT_EQ(twice.code, 1) << twice.output;
  EXPECT_NE(twice.output.find("--diff out would write out/y.exr twice"), std::string::npos)
      << twice.output;
  for (const char* folder : {"ref", "new"}) fs::remove(dir.path() / folder / "y.png");

  // Outputs of their own still work, into the compared folders too.
  EXPECT_EQ(illum("compare a.exr b.exr -q --diff d.exr --flip-map d.png --json d.json --junit "
                  "d.xml",
                  dir.path())
                .code,
            2);
  EXPECT_TRUE(fs::exists(dir.path() / "d.exr") && fs::exists(dir.path() / "d.png"));
  EXPECT_EQ(illum("compare ref new -q --diff new/diffs --json new/report.json", dir.path()).code,
            2);
  EXPECT_TRUE(fs::exists(dir.path() / "new/diffs/x.exr"));
}

// stdout and stderr apart.
struct SplitRun {
  int code = -1;
  std::string out, err;
};

SplitRun illumSplit(const std::string& args, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && '" + std::string(ILLUM_BINARY) + "' " +
                          args + " >.stdout 2>.stderr";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readText(cwd / ".stdout"),
          readText(cwd / ".stderr")};
}

size_t occurrences(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(CompareCli, EachErrorOnceOnStderrNamingTheOutputFlag) {
  // Errors used to come twice, in the report on stdout and on stderr, there with the file named
  // twice ("s.toml: s.toml: cannot read image"); a failed --flip-map was "cannot write preview".
  TempDir dir;
  write(dir.path() / "a.exr", constant(8, 8, 0.5f));
  write(dir.path() / "b.exr", constant(8, 8, 0.6f));
  dir.write("s.toml", "not an image\n");
  dir.write("file", "a file, not a folder\n");
  write(dir.path() / "ref/x.exr", constant(8, 8, 0.5f));
  fs::create_directory(dir.path() / "new");
  write(dir.path() / "small.exr", constant(4, 8, 0.5f));

  const struct {
    const char* args;
    int code;
    const char* error;  // the whole stderr line after "illum compare: error: "
  } cases[] = {
      {"s.toml s.toml", 4, "s.toml"},
      {"a.exr missing.exr", 4, "cannot read missing.exr: no such file"},
      {"a.exr b.exr --flip-map file/m.png", 4, "cannot write --flip-map file/m.png: "},
      {"a.exr b.exr --diff file/d.png", 4, "cannot write --diff file/d.png: "},
      {"a.exr b.exr --diff file/d.exr", 4, "cannot write --diff file/d.exr: "},
      {"a.exr b.exr --json file/r.json", 4, "cannot write --json file/r.json: "},
      {"a.exr b.exr --junit file/r.xml", 4, "cannot write --junit file/r.xml: "},
      {"ref new", 4, "x.exr: missing in the test folder"},
      {"a.exr small.exr", 3, "images differ in size (8x8 vs 4x8)\n"},  // no NOT COMPARABLE: in it
  };
  for (const auto& c : cases) {
    const SplitRun r = illumSplit(std::string("compare ") + c.args, dir.path());
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.out << r.err;
    EXPECT_EQ(occurrences(r.err, "error:"), 1u) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind(std::string("illum compare: error: ") + c.error, 0), 0u) << c.args << "\n"
                                                                                   << r.err;
    EXPECT_EQ(r.err.find("preview"), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.out.find("error:"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find("Comparing"), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(occurrences(r.out + r.err, "NOT COMPARABLE"), c.code == 3 ? 1u : 0u)
        << c.args << "\n"
        << r.out << r.err;
  }
  const SplitRun toml = illumSplit("compare s.toml s.toml", dir.path());
  EXPECT_EQ(toml.err.find("s.toml: s.toml"), std::string::npos) << toml.err;

  // --json - keeps its "error" on stdout; the report moves to stderr, the error once with it.
  const SplitRun json = illumSplit("compare a.exr missing.exr --json -", dir.path());
  EXPECT_EQ(json.code, 4);
  EXPECT_EQ(json.out.rfind("{\"version\": 1", 0), 0u) << json.out;
  EXPECT_NE(json.out.find("\"error\": \"cannot read missing.exr: no such file\""),
            std::string::npos)
      << json.out;
  EXPECT_EQ(occurrences(json.err, "cannot read missing.exr"), 1u) << json.err;
  EXPECT_NE(json.err.find("UNREADABLE"), std::string::npos) << json.err;
  // JUnit keeps the error in the testcase, which is all a CI page shows.
  ASSERT_EQ(illum("compare a.exr missing.exr -q --junit r.xml", dir.path()).code, 4);
  EXPECT_NE(readText(dir.path() / "r.xml").find("error: cannot read missing.exr"),
            std::string::npos);
}

// `illum render --crop` / `--tile` write the region as the EXR's data window. compare reported
// coordinates inside the window ("@ (24, 24, B)" for image pixel (40, 40), where idiff says
// (40, 40)) and compared two windows of one size at different places pixel by pixel.
TEST(CompareCli, CropsAndTilesReportImageCoordinatesAndOtherWindowsAreNotComparable) {
  TempDir dir;
  writeRoom(dir, "base", "0.6 0.6 0.6");
  for (const char* cmd :
       {"render base/room.toml -o full.exr --spp 4 -q",
        "render base/room.toml -o crop.exr --spp 4 --crop 16 16 48 48 -q",
        "render base/room.toml -o crop-again.exr --spp 4 --crop 16 16 48 48 -q",
        "render base/room.toml -o top.exr --spp 4 --tile 0/2 -q",
        "render base/room.toml -o bottom.exr --spp 4 --tile 1/2 -q",
        "merge top.exr bottom.exr -o merged.exr -q",
        "render base/room.toml -o stat-ref.exr --crop 16 16 48 48 --seed 1 --aov variance -q",
        "render base/room.toml -o stat-test.exr --crop 16 16 48 48 --seed 2 --aov variance -q"})
    ASSERT_EQ(illum(cmd, dir.path()).code, 0) << cmd;

  // One pixel of the crop changed, as oiiotool --paste +40+40 would: image pixel (40, 40).
  ExrContents crop;
  ASSERT_EQ(readExrContents(dir.path() / "crop.exr", crop), "");
  ASSERT_EQ(crop.dataWindow, (PixelRegion{16, 16, 48, 48}));
  FilmImage changed{crop.dataWindow, crop.rgba, crop.planes};
  changed.rgba.at(40 - 16, 40 - 16)[2] += 10.0f;
  ASSERT_EQ(writeExr(dir.path() / "changed.exr", changed, 64, 64, {}), "");
  // The same pixels at (0, 0) of the image.
  FilmImage shifted = changed;
  shifted.region = {0, 0, 32, 32};
  ASSERT_EQ(writeExr(dir.path() / "shifted.exr", shifted, 64, 64, {}), "");

  const CompareRun same = illum("compare crop.exr crop-again.exr", dir.path());
  EXPECT_EQ(same.code, 0) << same.output;
  EXPECT_NE(same.output.find("32x32 at (16, 16), 4 channels"), std::string::npos) << same.output;

  const CompareRun failed = illum(
      "compare crop.exr changed.exr --flip --json r.json --junit r.xml --diff d.exr", dir.path());
  EXPECT_EQ(failed.code, 2) << failed.output;
  EXPECT_NE(failed.output.find("@ (40, 40, B)"), std::string::npos) << failed.output;
  EXPECT_TRUE(std::regex_search(failed.output, std::regex("FLIP .*max [0-9.e+-]+ @ \\(40, 40\\)")))
      << failed.output;
  const std::string json = readText(dir.path() / "r.json");
  EXPECT_NE(json.find("\"x\": 40, \"y\": 40"), std::string::npos) << json;
  EXPECT_NE(json.find("\"x0\": 16, \"y0\": 16"), std::string::npos) << json;
  EXPECT_NE(json.find("\"max_x\": 40, \"max_y\": 40"), std::string::npos) << json;
  const std::string junit = readText(dir.path() / "r.xml");
  EXPECT_NE(junit.find("@ (40, 40, B)"), std::string::npos) << junit;
  ExrContents diff;  // the difference keeps the crop's place
  ASSERT_EQ(readExrContents(dir.path() / "d.exr", diff), "");
  EXPECT_EQ(diff.dataWindow, (PixelRegion{16, 16, 48, 48}));
  EXPECT_EQ(diff.displayWidth, 64);
  EXPECT_FLOAT_EQ(diff.rgba.at(24, 24)[2], -10.0f);

  // The statistical test's block coordinates are the image's too.
  const CompareRun stat =
      illum("compare stat-ref.exr stat-test.exr --statistical --json s.json", dir.path());
  EXPECT_LE(stat.code, 2) << stat.output;
  const std::string statJson = readText(dir.path() / "s.json");
  const std::regex worst("\"worst_(x|y)\": (-?[0-9]+)");
  size_t worstCount = 0;
  for (auto it = std::sregex_iterator(statJson.begin(), statJson.end(), worst);
       it != std::sregex_iterator(); ++it, ++worstCount) {
    const int v = std::stoi((*it)[2]);
    EXPECT_TRUE(v >= 16 && v < 48) << (*it)[0] << "\n" << statJson;
  }
  EXPECT_GT(worstCount, 0u) << statJson;

  // Windows that do not line up: NOT COMPARABLE (exit 3) naming both, as a size mismatch.
  const struct {
    const char* args;
    const char* error;
  } cases[] = {
      {"crop.exr shifted.exr",
       "images differ in data window (reference [16, 48) x [16, 48), test [0, 32) x [0, 32))"},
      {"top.exr bottom.exr",
       "images differ in data window (reference [0, 64) x [0, 32), test [0, 64) x [32, 64))"},
      {"crop.exr top.exr",
       "images differ in data window (reference [16, 48) x [16, 48), test [0, 64) x [0, 32))"},
      {"full.exr crop.exr",
       "images differ in data window (reference [0, 64) x [0, 64), test [16, 48) x [16, 48))"},
      {"full.exr top.exr", "images differ in size (64x64 vs 64x32)"},
  };
  for (const auto& c : cases) {
    const SplitRun r = illumSplit(std::string("compare ") + c.args, dir.path());
    EXPECT_EQ(r.code, 3) << c.args << "\n" << r.out << r.err;
    EXPECT_EQ(r.err, std::string("illum compare: error: ") + c.error + "\n") << c.args;
    EXPECT_EQ(occurrences(r.out + r.err, "NOT COMPARABLE"), 1u) << c.args << "\n" << r.out;
  }

  // merge's parts give the full frame back, which compares as any full render does.
  const CompareRun merged = illum("compare full.exr merged.exr", dir.path());
  EXPECT_EQ(merged.code, 0) << merged.output;
  EXPECT_EQ(merged.output.find(" at ("), std::string::npos) << merged.output;
}

TEST(CompareCli, HelpDocumentsEveryFlag) {
  TempDir dir;
  const CompareRun help = illum("compare --help", dir.path());
  EXPECT_EQ(help.code, 0);
  for (const char* flag : {"--fail",          "--failrelative",   "--failpercent",
                           "--hardfail",      "--allowfailures",  "--warn",
                           "--warnrelative",  "--warnpercent",    "--hardwarn",
                           "--channels",      "--diff",           "--abs",
                           "--scale",         "--flip",           "--flip-fail",
                           "--flip-map",      "--flip-ppd",       "--flip-tonemapper",
                           "--flip-exposure", "--flip-exposures", "--statistical",
                           "--reference2",    "--alpha",          "--allowed-fraction",
                           "--stat-map",      "--json",           "--junit",
                           "--quiet",         "Exit codes"})
    EXPECT_NE(help.output.find(flag), std::string::npos) << flag << "\n" << help.output;
}

}  // namespace
}  // namespace illum
