// Long renders as a user drives them (README, Long renders): interrupts that keep the work,
// resume, --write-every, time and noise limits, crops, tiles, sample ranges and their merge,
// and every refusal of merge and resume.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include "cli_support.h"
#include "film/checkpoint.h"
#include "film/exr_io.h"
#include "json_events.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using namespace cli_support;
using testing::TempDir;

// A box open towards the camera, lit by a lamp under its ceiling: every pixel sees diffuse
// interreflection, so renders take long enough to interrupt.
void writeRoom(const TempDir& dir, const std::string& wallKd = "0.7 0.7 0.7") {
  dir.write("room.mtl", "newmtl wall\nKd " + wallKd +
                            "\nnewmtl red\nKd 0.7 0.1 0.1\nnewmtl lamp\nKd 0 0 0\nKe 20 20 20\n");
  dir.write("room.obj",
            "mtllib room.mtl\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\n"
            "v 1 1 1\nv -1 1 1\nv -0.3 0.99 -0.3\nv 0.3 0.99 -0.3\nv 0.3 0.99 0.3\n"
            "v -0.3 0.99 0.3\no room\nusemtl wall\nf 1 2 3 4\nf 1 5 6 2\nf 4 3 7 8\nf 2 6 7 3\n"
            "o leftwall\nusemtl red\nf 1 4 8 5\no lamp\nusemtl lamp\nf 9 10 11 12\n");
  dir.write("room.toml",
            "obj = \"room.obj\"\n[camera]\nfrom = [0, 0, 3.2]\nto = [0, 0, 0]\nfov = 45\n"
            "[render]\nwidth = 48\nheight = 40\nspp = 16\n");
}

ExrContents readContents(const fs::path& path) {
  ExrContents c;
  EXPECT_EQ(readExrContents(path, c), "") << path;
  return c;
}

// Same pixels, same AOV planes, bit for bit.
void expectIdentical(const ExrContents& a, const ExrContents& b, const std::string& what) {
  EXPECT_EQ(a.dataWindow, b.dataWindow) << what;
  EXPECT_TRUE(a.rgba.pixels == b.rgba.pixels) << what;
  ASSERT_EQ(a.planes.size(), b.planes.size()) << what;
  for (size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(a.planes[i].name, b.planes[i].name) << what;
    EXPECT_TRUE(a.planes[i].values == b.planes[i].values) << what << " " << a.planes[i].name;
  }
}

double meanOf(const ImageRGBA& img, int c) {
  double s = 0;
  for (size_t i = 0; i < img.pixels.size() / 4; ++i) s += img.pixels[i * 4 + size_t(c)];
  return s / double(img.pixels.size() / 4);
}

// Waits for `pid`; returns its exit code, or 128 + signal when a signal killed it (as a shell
// reports it), with `killedBy` set.
int waitFor(pid_t pid, int* killedBy = nullptr) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) {
    if (killedBy) *killedBy = WTERMSIG(status);
    return 128 + WTERMSIG(status);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void sleepSeconds(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

int countTemporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  return n;
}

const std::string kAllAovs = "albedo,normal,depth,position,variance,spp,objectid,materialid";

TEST(RenderControl, InterruptKeepsAValidPartialImageAndResumeIsBitIdentical) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml --spp 2048 --progress none --aov " + kAllAovs;
  ASSERT_EQ(run(args + " -o full.exr", dir.path()).code, 0);
  const ExrContents full = readContents(dir.path() / "full.exr");

  const pid_t pid = spawnIllum(dir.path(), "render", "room.toml", "--spp", "2048", "--progress",
                               "none", "--aov", kAllAovs.c_str(), "-o", "part.exr");
  sleepSeconds(0.8);
  const auto signalled = std::chrono::steady_clock::now();
  ::kill(pid, SIGINT);
  EXPECT_EQ(waitFor(pid), 130);
  const double exitDelay =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count();
  EXPECT_LT(exitDelay, 1.5) << "the rows in flight finish within about a second";
  const ExrContents part = readContents(dir.path() / "part.exr");
  EXPECT_EQ(part.metadata.at("illum/complete"), "false");
  const int done = std::stoi(part.metadata.at("illum/samplesDone"));
  EXPECT_LT(done, 2048) << "interrupted before the end";
  EXPECT_TRUE(fs::exists(dir.path() / "part.exr.checkpoint"));
  EXPECT_EQ(countTemporaries(dir.path()), 0);
  // A valid estimate: its mean is the full render's within the noise of a few spp over
  // 1920 pixels.
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(meanOf(part.rgba, c), meanOf(full.rgba, c), 0.03 * meanOf(full.rgba, c));

  const CommandResult resumed = run(args + " -o part.exr --resume", dir.path());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming from"), std::string::npos) << resumed.output;
  const ExrContents finished = readContents(dir.path() / "part.exr");
  EXPECT_EQ(finished.metadata.at("illum/complete"), "true");
  expectIdentical(finished, full, "resumed vs uninterrupted");
  EXPECT_FALSE(fs::exists(dir.path() / "part.exr.checkpoint")) << "the finished image replaces it";
}

TEST(RenderControl, TermAndHupAlsoKeepThePartialImage) {
  for (int sig : {SIGTERM, SIGHUP}) {
    TempDir dir;
    writeRoom(dir);
    const pid_t pid = spawnIllum(dir.path(), "render", "room.toml", "--spp", "100000", "--progress",
                                 "none", "-o", "out.exr");
    sleepSeconds(0.5);
    ::kill(pid, sig);
    EXPECT_EQ(waitFor(pid), 128 + sig);
    ImageRGBA img;
    std::map<std::string, std::string> meta;
    ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "") << sig;
    EXPECT_EQ(meta["illum/complete"], "false");
    EXPECT_TRUE(fs::exists(dir.path() / "out.exr.checkpoint"));
  }
}

// `illum ARGS` in `dir`, sent SIGINT after half a second: its stderr and exit code. (Through a
// shell so that stderr is captured: the render is signalled from a background job.)
CommandResult interruptedRun(const TempDir& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir.path().string() + "' && ('" + ILLUM_BINARY + "' " + args +
                          " 2>err.txt & pid=$!; sleep 0.5; kill -INT $pid; wait $pid; echo $? > "
                          "code.txt)";
  CommandResult r;
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream err(dir.path() / "err.txt"), code(dir.path() / "code.txt");
  r.output.assign(std::istreambuf_iterator<char>(err), {});
  code >> r.code;
  return r;
}

TEST(RenderControl, InterruptMessageSaysWhatWasKeptAndHowToResume) {
  TempDir dir;
  writeRoom(dir);
  const CommandResult r =
      interruptedRun(dir, "render room.toml --spp 100000 --progress none -o \"x--resume o.exr\"");
  const std::string& text = r.output;
  EXPECT_EQ(r.code, 130);
  EXPECT_NE(text.find("interrupted by SIGINT"), std::string::npos) << text;
  // The command to paste: the name quoted for a shell, and --resume added although the name
  // holds that text (it was left off, and the name printed in quotes a shell splits wrongly).
  EXPECT_NE(text.find("continue with: "), std::string::npos) << text;
  EXPECT_NE(text.find(" -o 'x--resume o.exr' --resume\n"), std::string::npos) << text;
  // "kept L spp" or, stopped mid-pass, "kept L to H spp": the most a pixel holds is what a
  // resume that asks for fewer reports.
  std::smatch kept;
  ASSERT_TRUE(std::regex_search(text, kept, std::regex("kept ([0-9]+)( to ([0-9]+))? spp")))
      << text;
  const std::string most = kept[3].matched ? kept[3].str() : kept[1].str();
  const CommandResult fewer =
      run("render room.toml --spp 1 --progress none -o 'x--resume o.exr' --resume", dir.path());
  EXPECT_EQ(fewer.code, 2) << fewer.output;
  EXPECT_NE(fewer.output.find("hold up to " + most + " spp, more than the 1 asked for"),
            std::string::npos)
      << text << fewer.output;
}

// Under --progress json an interrupt ends with a summary event, as a finished render does, that
// also names the signal and the command to continue with. It was a text line among the events.
TEST(RenderControl, AnInterruptUnderProgressJsonEndsWithASummaryEvent) {
  TempDir dir;
  writeRoom(dir);
  const CommandResult r =
      interruptedRun(dir, "render room.toml --spp 100000 --progress json -o o.exr");
  const std::string& text = r.output;
  EXPECT_EQ(r.code, 130);
  const std::vector<Json> events = json_events::jsonLines(text);
  ASSERT_FALSE(events.empty()) << text;
  const Json& last = events.back();
  ASSERT_EQ(last.find("event")->string(), "summary") << text;
  EXPECT_EQ(last.find("interrupted_by")->string(), "SIGINT") << text;
  const std::string wrote = last.find("wrote")->compactDump();
  EXPECT_NE(wrote.find("o.exr\""), std::string::npos) << text;
  EXPECT_NE(wrote.find("o.exr.checkpoint"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir.path() / "o.exr.checkpoint"));
  const std::string again = last.find("continue_with")->string();
  EXPECT_NE(again.find("render room.toml"), std::string::npos) << text;
  EXPECT_NE(again.find(" --resume"), std::string::npos) << text;
  EXPECT_GE(last.find("spp_max")->number(), last.find("spp_min")->number());
  const double share = last.find("samples_share")->number();
  EXPECT_TRUE(share >= 0 && share < 1) << text;
}

// --write-every shorter than a write (all AOVs at 128x128 take milliseconds) still renders: the
// next deadline counts from the end of the write. It was set before, so every pass paused at
// once and the render never went on.
TEST(RenderControl, WriteEveryShorterThanAWriteStillFinishes) {
  TempDir dir;
  writeRoom(dir);
  const CommandResult r = runWith("timeout 120",
                                  "render room.toml --res 128x128 --spp 64 --no-preview -o w.exr "
                                  "--aov albedo,normal,depth,position,variance,spp "
                                  "--write-every 0.0001 --progress none",
                                  dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() / "w.exr"));
}

// A checkpoint that cannot be written is refused before the render, as the EXR is: a finished
// part rendered to 100% and then lost everything (exit 4, no EXR).
TEST(RenderControl, AnUnwritableCheckpointIsRefusedBeforeRendering) {
  TempDir dir;
  writeRoom(dir);
  fs::create_directories(dir.path() / "p.exr.checkpoint");
  const CommandResult r = run("render room.toml --tile 0/2 -o p.exr --progress none", dir.path());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("the checkpoint: cannot write p.exr.checkpoint"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "p.exr"));
}

TEST(RenderControl, SecondInterruptExitsAtOnceLeavingThePreviousOutput) {
  TempDir dir;
  writeRoom(dir);
  ASSERT_EQ(run("render room.toml -q -o out.exr", dir.path()).code, 0);
  std::ifstream in(dir.path() / "out.exr", std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(in)), {});
  // A large frame, so that writing its partial image and checkpoint (150 MB) takes a while:
  // the second Ctrl-C, 30 ms after the first, comes while the first one is being handled.
  const pid_t pid = spawnIllum(dir.path(), "render", "room.toml", "--res", "1500x1500", "--spp",
                               "100000", "--progress", "none", "-o", "out.exr");
  sleepSeconds(1.0);
  ::kill(pid, SIGINT);
  sleepSeconds(0.03);
  ::kill(pid, SIGINT);
  int killedBy = 0;
  waitFor(pid, &killedBy);
  EXPECT_EQ(killedBy, SIGINT) << "the second Ctrl-C ends the process at once";
  std::ifstream again(dir.path() / "out.exr", std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(again)), {});
  EXPECT_TRUE(before == after) << "the previous complete output is untouched";
  EXPECT_EQ(countTemporaries(dir.path()), 0);
}

TEST(RenderControl, WriteEveryRewritesAnIncompleteImageUntilTheEnd) {
  TempDir dir;
  writeRoom(dir);
  const pid_t pid = spawnIllum(dir.path(), "render", "room.toml", "--spp", "100000", "--progress",
                               "none", "--write-every", "0.3", "-o", "out.exr");
  bool seen = false;
  for (int i = 0; i < 200 && !seen; ++i) {
    sleepSeconds(0.05);
    seen = fs::exists(dir.path() / "out.exr");
  }
  ASSERT_TRUE(seen) << "a partial image appears while the render runs";
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "still running";
  ImageRGBA img;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
  EXPECT_EQ(meta["illum/complete"], "false");
  EXPECT_TRUE(fs::exists(dir.path() / "out.exr.checkpoint"));
  ::kill(pid, SIGINT);
  EXPECT_EQ(waitFor(pid), 130);

  // A short render with --write-every ends with the complete image.
  ASSERT_EQ(run("render room.toml -q --write-every 0.01 -o done.exr", dir.path()).code, 0);
  ASSERT_EQ(readExr(dir.path() / "done.exr", img, &meta), "");
  EXPECT_EQ(meta["illum/complete"], "true");
  EXPECT_EQ(meta["illum/spp"], "16");
}

TEST(RenderControl, TimeLimitStopsWithinOnePassWithACompleteImage) {
  TempDir dir;
  writeRoom(dir);
  const auto start = std::chrono::steady_clock::now();
  const CommandResult r =
      run("render room.toml --spp 1000000 --time-limit 1 --progress none -o out.exr", dir.path());
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.code, 0) << r.output;
  ImageRGBA img;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
  EXPECT_EQ(meta["illum/complete"], "true");
  EXPECT_EQ(meta["illum/stoppedBy"], "time-limit");
  const int spp = std::stoi(meta["illum/spp"]);
  EXPECT_GT(spp, 1);
  EXPECT_LT(spp, 1000000);
  EXPECT_EQ(meta["illum/samplesDone"], meta["illum/spp"]) << "every pixel has the same spp";
  // A pass here is at most 32 spp of 1920 pixels (well under 0.2 s): the render stops before
  // a pass that would not fit, so it never runs past the limit by more than one pass.
  const double seconds = std::stod(meta["illum/renderSeconds"]);
  EXPECT_LT(seconds, 1.2);
  EXPECT_GT(seconds, 0.5) << "it used the time it had";
  EXPECT_LT(wall, 3.0);
  EXPECT_NE(r.output.find("time limit"), std::string::npos) << r.output;
}

TEST(RenderControl, NoiseThresholdSamplesNoisyPixelsLongerAndIsDeterministic) {
  TempDir dir;
  writeRoom(dir);
  // The room fills the middle of the frame; around it the camera sees the black background,
  // which has no noise at all and stops at the minimum.
  const std::string args =
      "render room.toml --spp 512 --noise-threshold 0.05 --aov spp,variance --progress none ";
  ASSERT_EQ(run(args + "-o a.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--threads 1 --pass-spp 7 -o b.exr", dir.path()).code, 0);
  const ExrContents a = readContents(dir.path() / "a.exr"), b = readContents(dir.path() / "b.exr");
  expectIdentical(a, b, "adaptive with other threads and passes");
  const std::vector<float>* spp = nullptr;
  for (const auto& p : a.planes)
    if (p.name == "spp") spp = &p.values;
  ASSERT_TRUE(spp);
  const int w = a.rgba.width;
  const float corner = (*spp)[0];
  const float centre = (*spp)[size_t(a.rgba.height / 2) * size_t(w) + size_t(w / 2)];
  EXPECT_EQ(corner, 16.0f) << "flat: stops at the minimum";
  EXPECT_GT(centre, 32.0f) << "noisy: keeps sampling";
  double total = 0;
  for (float s : *spp) total += s;
  EXPECT_LT(total / double(spp->size()), 512.0 * 0.8) << "fewer samples than a fixed render";
  EXPECT_EQ(a.metadata.at("illum/noiseThreshold"), "0.05");
}

TEST(RenderControl, CropAndTilesAreTheSamePixelsAsTheFullRender) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml -q --aov " + kAllAovs + " ";
  ASSERT_EQ(run(args + "-o full.exr", dir.path()).code, 0);
  const ExrContents full = readContents(dir.path() / "full.exr");
  auto expectSamePixels = [&](const ExrContents& part, const std::string& what) {
    EXPECT_EQ(part.displayWidth, 48) << what;
    EXPECT_EQ(part.displayHeight, 40) << what;
    const PixelRegion& r = part.dataWindow;
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) {
        const size_t i = size_t(y - r.y0) * size_t(r.width()) + size_t(x - r.x0);
        const size_t j = size_t(y) * 48 + size_t(x);
        for (int c = 0; c < 4; ++c)
          ASSERT_EQ(part.rgba.pixels[i * 4 + size_t(c)], full.rgba.pixels[j * 4 + size_t(c)])
              << what << " at " << x << "," << y;
        for (size_t k = 0; k < part.planes.size(); ++k)
          ASSERT_EQ(part.planes[k].values[i], full.planes[k].values[j])
              << what << " " << part.planes[k].name;
      }
  };
  ASSERT_EQ(run(args + "--crop 5 7 31 22 -o crop.exr", dir.path()).code, 0);
  const ExrContents crop = readContents(dir.path() / "crop.exr");
  EXPECT_EQ(crop.dataWindow, (PixelRegion{5, 7, 31, 22}));
  expectSamePixels(crop, "crop");
  for (int k = 0; k < 4; ++k) {
    const std::string name = "tile" + std::to_string(k) + ".exr";
    ASSERT_EQ(run(args + "--tile " + std::to_string(k) + "/4 -o " + name, dir.path()).code, 0);
    expectSamePixels(readContents(dir.path() / name), name);
  }
}

TEST(RenderControl, MergeOfTilesAndSampleRangesIsBitIdentical) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml -q --aov " + kAllAovs + " ";
  ASSERT_EQ(run(args + "-o full.exr", dir.path()).code, 0);
  const ExrContents full = readContents(dir.path() / "full.exr");
  // Three tiles.
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(run(args + "--tile " + std::to_string(k) + "/3 -o t" + std::to_string(k) + ".exr",
                  dir.path())
                  .code,
              0);
  CommandResult m = run("merge t0.exr t1.exr t2.exr -o tiles.exr", dir.path());
  ASSERT_EQ(m.code, 0) << m.output;
  expectIdentical(readContents(dir.path() / "tiles.exr"), full, "merged tiles");
  // Sample ranges, given in any order, one of them by its checkpoint.
  for (const char* range : {"0:3", "3:4", "4:16"})
    ASSERT_EQ(run(args + "--samples " + range + " -o s" + std::string(range).substr(0, 1) + ".exr",
                  dir.path())
                  .code,
              0);
  m = run("merge s4.exr s0.exr s3.exr.checkpoint -o samples.exr", dir.path());
  ASSERT_EQ(m.code, 0) << m.output;
  const ExrContents samples = readContents(dir.path() / "samples.exr");
  expectIdentical(samples, full, "merged sample ranges");
  EXPECT_EQ(samples.metadata.at("illum/complete"), "true");
  EXPECT_EQ(samples.metadata.at("illum/spp"), "16");
  // Both splits at once: the top tile whole, the bottom one in two sample ranges.
  ASSERT_EQ(run(args + "--tile 0/2 -o a.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 --samples 0:9 -o b.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 --samples 9:16 -o c.exr", dir.path()).code, 0);
  ASSERT_EQ(run("merge a.exr b.exr c.exr -o both.exr -q", dir.path()).code, 0);
  expectIdentical(readContents(dir.path() / "both.exr"), full, "tiles and ranges");
}

// The merged EXR's metadata is the whole render's, as the single render writes it, also when
// only the parts' checkpoints are left (README, Output and Long renders).
TEST(RenderControl, MergedMetadataIsTheWholeRendersEvenFromCheckpointsAlone) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml -q --sampler independent --aov objectid,materialid ";
  ASSERT_EQ(run(args + "-o full.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--samples 0:5 -o a.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--samples 5:16 -o b.exr", dir.path()).code, 0);
  fs::create_directories(dir.path() / "ck");
  for (const char* part : {"a", "b"})
    fs::copy_file(dir.path() / (std::string(part) + ".exr.checkpoint"),
                  dir.path() / "ck" / (std::string(part) + ".exr.checkpoint"));
  ASSERT_EQ(run("merge a.exr b.exr -o m.exr -q", dir.path()).code, 0);
  ASSERT_EQ(run("merge ck/a.exr.checkpoint ck/b.exr.checkpoint -o ck/m.exr -q", dir.path()).code,
            0);
  const ExrContents full = readContents(dir.path() / "full.exr");
  // Keys of the run, not of the image.
  const std::set<std::string> ofTheRun = {
      "capDate",       "illum/commandLine", "illum/renderSeconds",
      "illum/threads", "illum/host",        "renderTimeSeconds"};
  for (const char* merged : {"m.exr", "ck/m.exr"}) {
    ExrContents m = readContents(dir.path() / merged);
    expectIdentical(m, full, merged);
    for (const auto& [key, value] : full.metadata) {
      if (ofTheRun.count(key)) continue;
      ASSERT_TRUE(m.metadata.count(key)) << merged << " lacks " << key;
      EXPECT_EQ(m.metadata.at(key), value) << merged << " " << key;
    }
    EXPECT_TRUE(
        std::regex_match(m.metadata["capDate"], std::regex("20[0-9]{2}:[01][0-9]:[0-3][0-9] "
                                                           "[0-2][0-9]:[0-5][0-9]:[0-5][0-9]")))
        << merged << " " << m.metadata["capDate"];
  }
  EXPECT_EQ(full.metadata.at("illum/sppRequested"), "16");
  EXPECT_EQ(full.metadata.at("illum/sampler"), "independent");
  EXPECT_NE(full.metadata.at("illum/objectIds").find("room"), std::string::npos);
}

// Rewrites one field of a checkpoint (keeping it valid otherwise).
void setCheckpointField(const fs::path& checkpoint, const std::string& key,
                        const std::string& value) {
  Film film;
  CheckpointFields fields;
  ASSERT_EQ(readCheckpoint(checkpoint, film, fields), "");
  fields[key] = value;
  ASSERT_EQ(writeCheckpoint(checkpoint, film, fields), "");
}

TEST(RenderControl, MergeRefusesPartsThatAreNotOneRender) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml -q ";
  ASSERT_EQ(run(args + "--tile 0/2 -o a.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 -o b.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 --seed 5 -o seed.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 --max-depth 3 -o depth.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--samples 0:10 -o s1.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--samples 8:16 -o s2.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--samples 10:16 -o s3.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 -o version.exr", dir.path()).code, 0);
  setCheckpointField(dir.path() / "version.exr.checkpoint", "version", "0.0.1");
  ASSERT_EQ(run(args + "--tile 1/2 -o incomplete.exr", dir.path()).code, 0);
  setCheckpointField(dir.path() / "incomplete.exr.checkpoint", "complete", "false");
  // A tile of fewer spp, and one stopped short of its spp (as --time-limit leaves it: complete,
  // with fewer samples reached than asked for).
  ASSERT_EQ(run(args + "--tile 1/2 --spp 8 -o spp8.exr", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--tile 1/2 --spp 8 -o stopped.exr", dir.path()).code, 0);
  setCheckpointField(dir.path() / "stopped.exr.checkpoint", "samples", "0 16");
  writeRoom(dir, "0.6 0.7 0.7");  // another scene: one material changed
  ASSERT_EQ(run(args + "--tile 1/2 -o scene.exr", dir.path()).code, 0);
  ASSERT_EQ(run("merge a.exr b.exr -o ok.exr -q", dir.path()).code, 0) << "the control";
  fs::create_directories(dir.path() / "dirpart.exr.checkpoint");

  const struct {
    const char* parts;
    const char* says;
  } cases[] = {
      {"a.exr seed.exr",
       "part seed.exr is not from the same render as the first part, a.exr: "
       "its seed is 5, the first part's is 0"},
      {"a.exr spp8.exr",
       "part spp8.exr: holds samples [0, 8) of pixels [0, 48) x [20, 40), but "
       "part a.exr goes to sample 16"},
      {"a.exr stopped.exr", "part stopped.exr: stopped at sample 8 of the 16 it asked for"},
      {"a.exr depth.exr", "maxDepth"},
      {"a.exr scene.exr", "sceneHash"},
      {"a.exr version.exr", "version is 0.0.1"},
      {"a.exr incomplete.exr", "incomplete"},
      {"a.exr b.exr b.exr", "overlap"},
      {"a.exr a.exr b.exr", "overlap"},
      {"a.exr", "do not cover"},
      {"s1.exr s2.exr", "overlap: both hold samples [8, 10)"},
      {"s3.exr", "lack some of samples [0, 16)"},
      {"a.exr missing.exr", "no such file"},
      {"a.exr dirpart.exr", "dirpart.exr.checkpoint: a directory, not a file"},
      {"a.exr s1.exr s3.exr", "overlap"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(std::string("merge ") + c.parts + " -o out.exr", dir.path());
    EXPECT_EQ(r.code, 2) << c.parts << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.parts << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out.exr")) << "nothing written on a refusal";

  // The output is an EXR, and never one of the parts (usage errors, before any part is read).
  const auto before = fs::last_write_time(dir.path() / "a.exr");
  for (const char* output : {"a.exr", "./b.exr", "a.exr.checkpoint", "m.png", "m.hdr"}) {
    const CommandResult r = run(std::string("merge a.exr b.exr -o ") + output, dir.path());
    EXPECT_EQ(r.code, 1) << output << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string(output).ends_with(".exr") ? "itself" : "writes an EXR"),
              std::string::npos)
        << output << "\n"
        << r.output;
  }
  EXPECT_EQ(before, fs::last_write_time(dir.path() / "a.exr"));
  EXPECT_FALSE(fs::exists(dir.path() / "m.png"));
  EXPECT_EQ(run("merge a.exr b.exr -o ''", dir.path()).code, 1);
}

TEST(RenderControl, ResumeRefusesACheckpointOfAnotherRender) {
  TempDir dir;
  writeRoom(dir);
  const std::string args = "render room.toml -q --keep-checkpoint -o out.exr ";
  auto expectRefused = [&](const std::string& extra, const char* says) {
    const CommandResult r = run(args + "--resume " + extra, dir.path());
    EXPECT_EQ(r.code, 2) << extra << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << extra << "\n" << r.output;
  };
  ASSERT_EQ(run(args + "--spp 8", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "out.exr.checkpoint")) << "--keep-checkpoint";
  expectRefused("--seed 9", "seed is 0, this render's is 9");
  expectRefused("--max-depth 2", "maxDepth");
  expectRefused("--res 50x40", "region is 0 0 48 40");
  expectRefused("--spp 4", "more than the 4 asked for");
  expectRefused("--crop 0 0 8 8", "region");
  expectRefused("--aov albedo", "aovs");
  // Settings as the EXR metadata writes them, and the one the user changed.
  expectRefused("--clamp-indirect 2", "its clampIndirect is off, this render's is 2");
  expectRefused("--spp 1024 --noise-threshold 0.1",
                "its noiseThreshold is off, this render's is 0.1");
  setCheckpointField(dir.path() / "out.exr.checkpoint", "version", "0.0.1");
  expectRefused("", "version is 0.0.1");
  ASSERT_EQ(run(args + "--spp 8", dir.path()).code, 0);
  writeRoom(dir, "0.6 0.7 0.7");
  expectRefused("", "sceneHash");
  writeRoom(dir);
  {
    std::fstream f(dir.path() / "out.exr.checkpoint",
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-20, std::ios::end);
    f.put('\x7f');
  }
  expectRefused("", "damaged");
  // A complete checkpoint continues to more samples, to the same bits as one longer render.
  ASSERT_EQ(run(args + "--spp 8", dir.path()).code, 0);
  ASSERT_EQ(run(args + "--spp 24 --resume", dir.path()).code, 0);
  ASSERT_EQ(run("render room.toml -q --spp 24 -o direct.exr", dir.path()).code, 0);
  expectIdentical(readContents(dir.path() / "out.exr"), readContents(dir.path() / "direct.exr"),
                  "8 then 16 more");
  // No checkpoint: --resume starts from the first sample (a requeued farm task's first run).
  fs::remove(dir.path() / "out.exr.checkpoint");
  const CommandResult fresh = run("render room.toml --resume -o out.exr", dir.path());
  EXPECT_EQ(fresh.code, 0);
  EXPECT_NE(fresh.output.find("no checkpoint"), std::string::npos) << fresh.output;
}

// What changes the pixels besides the settings is in the identity: the camera as rendered (the
// auto view), the lookdev stage, the files an OBJ calls and the texture maps (README, Long
// renders). A resume or merge across any of them is refused naming what differs; the same
// scene still resumes and merges.
TEST(RenderControl, ResumeAndMergeRefuseAnotherViewStageCalledFileOrTexture) {
  TempDir dir;
  writeRoom(dir);
  auto expectRefused = [&](const std::string& args, const char* says) {
    const CommandResult r = run(args, dir.path());
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << args << "\n" << r.output;
  };
  // A bare OBJ: the auto camera's view.
  const std::string bare = "render room.obj -q --res 24x20 --keep-checkpoint -o v.exr ";
  ASSERT_EQ(run(bare + "--spp 4", dir.path()).code, 0);
  expectRefused(bare + "--spp 8 --resume --view top", "its camera is perspective from");
  ASSERT_EQ(run(bare + "--spp 8 --resume", dir.path()).code, 0) << "the same view resumes";
  const std::string tiles = "render room.obj -q --res 24x20 --spp 4 ";
  ASSERT_EQ(run(tiles + "--tile 0/2 --view top -o top0.exr", dir.path()).code, 0);
  ASSERT_EQ(run(tiles + "--tile 1/2 -o auto1.exr", dir.path()).code, 0);
  expectRefused("merge top0.exr auto1.exr -o m.exr", "camera");

  // A [lookdev] scene: the ball and the material.
  dir.write("ld.toml",
            "[lookdev]\nmaterial = \"room.mtl:red\"\nball = \"sphere\"\n"
            "[render]\nwidth = 16\nheight = 16\nspp = 2\n");
  const std::string ld = "render ld.toml -q --keep-checkpoint -o ld.exr ";
  ASSERT_EQ(run(ld, dir.path()).code, 0);
  expectRefused(ld + "--spp 4 --resume --set 'lookdev.ball=\"cube\"'", "its lookdev is");
  expectRefused(ld + "--spp 4 --resume --set 'lookdev.material=\"room.mtl:wall\"'",
                "its lookdev is material=red");
  ASSERT_EQ(run(ld + "--spp 4 --resume", dir.path()).code, 0) << "the same stage resumes";

  // A called OBJ edited between the runs (the lamp moved).
  dir.write("main.obj", "call room.obj\n");
  dir.write("main.toml",
            "obj = \"main.obj\"\n[camera]\nfrom = [0, 0, 3.2]\nto = [0, 0, 0]\nfov = 45\n"
            "[render]\nwidth = 24\nheight = 20\nspp = 4\n");
  const std::string called = "render main.toml -q --keep-checkpoint -o c.exr ";
  ASSERT_EQ(run(called, dir.path()).code, 0);
  {
    std::ifstream in(dir.path() / "room.obj");
    std::string obj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    obj.replace(obj.find("v -0.3 0.99 -0.3"), 16, "v -0.4 0.99 -0.3");
    dir.write("room.obj", obj);
  }
  expectRefused(called + "--spp 8 --resume", "sceneHash");
  writeRoom(dir);
  ASSERT_EQ(run(called + "--spp 8 --resume", dir.path()).code, 0) << "the same files resume";

  // A texture replaced by another of the same size.
  dir.write("quad.obj",
            "mtllib quad.mtl\nusemtl checker\n"
            "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "f 1/1 2/2 3/3 4/4\n");
  dir.write("quad.mtl", "newmtl checker\nKd 1 1 1\nmap_Kd checker.ppm\n");
  dir.write("checker.ppm", "P3\n2 2\n255\n255 0 0  0 0 255\n0 0 255  255 0 0\n");
  dir.write("quad.toml",
            "obj = \"quad.obj\"\n[camera]\nfrom = [0.0, 0.0, 3.0]\nto = [0.0, 0.0, 0.0]\n"
            "fov = 40.0\n[render]\nwidth = 16\nheight = 16\nspp = 2\n"
            "[environment]\ncolor = [1.0, 1.0, 1.0]\n");
  const std::string textured = "render quad.toml -q --tile 0/2 -o t0.exr";
  ASSERT_EQ(run(textured, dir.path()).code, 0);
  dir.write("checker.ppm", "P3\n2 2\n255\n0 0 255  255 0 0\n255 0 0  0 0 255\n");
  ASSERT_EQ(run("render quad.toml -q --tile 1/2 -o t1.exr", dir.path()).code, 0);
  expectRefused("merge t0.exr t1.exr -o t.exr", "sceneHash");
}

TEST(RenderControl, UsageErrorsOfTheLongRenderOptions) {
  TempDir dir;
  writeRoom(dir);
  const struct {
    const char* args;
    int code;
    const char* says;
  } cases[] = {
      {"--crop 0 0 8 8 --tile 0/2", 1, "give one"},
      {"--crop 0 0 80 8", 1, "inside"},
      {"--crop 4 4 4 8", 1, "non-empty"},
      {"--tile 2/2", 1, "K/N"},
      {"--samples 5:5", 1, "A:B"},
      {"--samples 0:8 --noise-threshold 0.1", 1, "cannot be combined"},
      {"--aov albedo,bogus", 1, "unknown AOV \"bogus\""},
      {"--time-limit -1", 1, ">= 0"},
      {"--time-limit nan", 1, "'nan' is not a finite number >= 0"},
      {"--clamp-indirect nan", 1, "'nan' is not a finite number >= 0"},
      {"--noise-threshold inf", 1, "'inf' is not a finite number >= 0"},
      {"--set 'output.aovs=[\"nope\"]'", 2, "output.aovs"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(std::string("render room.toml -o x.exr ") + c.args, dir.path());
    EXPECT_EQ(r.code, c.code) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
}

TEST(RenderControl, ClampIndirectDimsOnlyTheIndirectLightAndIsRecorded) {
  TempDir dir;
  writeRoom(dir);
  ASSERT_EQ(run("render room.toml -q --max-depth 2 -o direct.exr", dir.path()).code, 0);
  ASSERT_EQ(run("render room.toml -q --max-depth 2 --clamp-indirect 0.01 -o direct-clamped.exr",
                dir.path())
                .code,
            0);
  ASSERT_EQ(run("render room.toml -q -o plain.exr", dir.path()).code, 0);
  ASSERT_EQ(run("render room.toml -q --clamp-indirect 0.01 -o clamped.exr", dir.path()).code, 0);
  const ExrContents direct = readContents(dir.path() / "direct.exr");
  const ExrContents directClamped = readContents(dir.path() / "direct-clamped.exr");
  const ExrContents plain = readContents(dir.path() / "plain.exr");
  const ExrContents clamped = readContents(dir.path() / "clamped.exr");
  // Two segments are direct light only: the clamp leaves it alone, bit for bit (clamped renders
  // left the SIMD kernel for the general path, whose last bits differ).
  expectIdentical(directClamped, direct, "--max-depth 2 with and without the clamp");
  // So does a limit that no sample reaches.
  ASSERT_EQ(run("render room.toml -q --clamp-indirect 1e30 -o unreached.exr", dir.path()).code, 0);
  expectIdentical(readContents(dir.path() / "unreached.exr"), plain, "--clamp-indirect 1e30");
  // With interreflection it takes energy off the indirect part only.
  EXPECT_LT(meanOf(clamped.rgba, 1), meanOf(plain.rgba, 1) * 0.98);
  EXPECT_GT(meanOf(clamped.rgba, 1), meanOf(direct.rgba, 1) * 0.999);
  EXPECT_EQ(clamped.metadata.at("illum/clampIndirect"), "0.01");
  EXPECT_EQ(plain.metadata.at("illum/clampIndirect"), "off");
}

}  // namespace
}  // namespace illum
