// illum lookdev as a user runs it (issue #10): a three-material sheet with labelled cells, an
// Ns sweep whose highlights shrink, a turntable that cycles, [lookdev] scene files, --watch
// surviving edits and a broken MTL, and the --serve page in headless Chromium.
#include <arpa/inet.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>
#include <utility>

#include "cli_support.h"
#include "core/json.h"
#include "film/exr_io.h"
#include "film/exr_parts.h"
#include "json_events.h"
#include "lookdev/lookdev_stage.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using cli_support::run;

fs::path freshDir(const std::string& name) {
  // Per process: two suites running at once (two checkouts' CI) must not share folders.
  const fs::path d =
      fs::temp_directory_path() / ("illum_lookdev_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeFile(const fs::path& p, const std::string& text) {
  // Written beside and renamed, as editors save: a watcher never reads half a file.
  const fs::path tmp = p.string() + ".tmp";
  std::ofstream(tmp) << text;
  fs::rename(tmp, p);
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kThree =
    "newmtl red\nKd 0.8 0.05 0.05\nillum 1\n\n"
    "newmtl green_shiny\nKd 0.05 0.6 0.05\nKs 0.4 0.4 0.4\nNs 300\nillum 2\n\n"
    "newmtl chrome\nKd 0.9 0.9 0.9\nPm 1\nPr 0.1\n";

Vec3f meanRgb(const ImageRGBA& img) {
  Vec3f s(0.0f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      s += Vec3f(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2]);
  return s / float(img.width * img.height);
}

float meanAbsDiff(const ImageRGBA& a, const ImageRGBA& b) {
  double d = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) d += std::fabs(a.pixels[i] - b.pixels[i]);
  return float(d / double(a.pixels.size()));
}

TEST(LookdevCli, ThreeMaterialsGiveThreeLabelledCells) {
  const fs::path dir = freshDir("three");
  writeFile(dir / "lib.mtl", kThree);
  auto r = run("lookdev lib.mtl -o sheet.exr --res 64x64 --spp 8 -q", dir);
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir / "sheet.png"));
  std::vector<ExrPart> parts;
  ASSERT_EQ(readExrParts(dir / "sheet.exr", parts), "");
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[0].name, "sheet");
  EXPECT_EQ(parts[1].name, "red");
  EXPECT_EQ(parts[2].name, "green_shiny");
  EXPECT_EQ(parts[3].name, "chrome");
  const Vec3f red = meanRgb(parts[1].image), green = meanRgb(parts[2].image),
              chrome = meanRgb(parts[3].image);
  EXPECT_GT(red.x, 1.5f * red.y);
  EXPECT_GT(green.y, 1.5f * green.x);
  EXPECT_GT(meanAbsDiff(parts[1].image, parts[3].image), 0.02f);
  EXPECT_LT(std::fabs(chrome.x - chrome.y), 0.3f * chrome.x);
  // Labels: text pixels in the band under each cell of the sheet.
  const ImageRGBA& sheet = parts[0].image;
  for (size_t c = 1; c < 4; ++c) {
    const PixelRegion cell = parts[c].window;
    int text = 0;
    for (int y = cell.y1; y < sheet.height; ++y)
      for (int x = cell.x0; x < cell.x1; ++x) text += sheet.at(x, y)[1] > 0.4f;
    EXPECT_GT(text, 30) << parts[c].name;
    EXPECT_NE(parts[c].strings["illum/label"].find(c == 2 ? "illum 2" : "illum"),
              std::string::npos);
  }
  // Usage and load errors.
  EXPECT_EQ(run("lookdev lib.mtl --material nope -q", dir).code, 2);
  EXPECT_EQ(run("lookdev lib.mtl --sweep Ns -q", dir).code, 1);
  // A swept statement illum keeps but does not use (a typo) would give identical cells.
  const cli_support::CommandResult typo = run("lookdev lib.mtl --sweep Nss=10,50 -q", dir);
  EXPECT_EQ(typo.code, 1);
  EXPECT_NE(typo.output.find("--sweep 'Nss': the cells would not differ (unknown statement 'Nss'"),
            std::string::npos)
      << typo.output;
  EXPECT_EQ(run("lookdev lib.mtl --sweep map_ao=a.png,b.png -q", dir).code, 1);
  // NaN and negative light are refused, not rendered black or negative.
  EXPECT_EQ(run("lookdev lib.mtl --env-intensity nan -q", dir).code, 1);
  EXPECT_EQ(run("lookdev lib.mtl --env-intensity -1 -q", dir).code, 1);
  EXPECT_EQ(run("lookdev lib.mtl --env-rotation inf -q", dir).code, 1);
  EXPECT_EQ(run("lookdev missing.mtl -q", dir).code, 2);
}

// A sweep's messages: a value the MTL parser cannot read is refused with the sweep's name (the
// cell would silently keep the statement out), and the material's other warnings keep their
// lines in the file and come once, however many cells.
TEST(LookdevCli, SweepValuesAreCheckedAndWarningsKeepTheirLines) {
  const fs::path dir = freshDir("sweep_messages");
  writeFile(dir / "lib.mtl",
            "newmtl first\nKd 1 1 1\n\nnewmtl tex\nKd 0.5 0.5 0.5\nmap_Kd missing.png\nNs 10\n");
  const std::string common = "lookdev lib.mtl --material tex --res 16x16 --spp 1 --no-labels ";
  const cli_support::CommandResult colour = run(common + "--sweep Kd=1,2", dir);
  EXPECT_EQ(colour.code, 1);
  EXPECT_NE(colour.output.find("--sweep 'Kd=1,2': colour expects 1 or 3 numbers\n"),
            std::string::npos)
      << colour.output;
  const cli_support::CommandResult scalar = run(common + "--sweep Ns=10,x", dir);
  EXPECT_EQ(scalar.code, 1);
  EXPECT_NE(scalar.output.find("--sweep 'Ns=x': 'Ns' expects a number"), std::string::npos)
      << scalar.output;
  EXPECT_EQ(run(common + "--sweep map_Kd.-s=1,a", dir).code, 1);
  // An out-of-range value is refused, without the fallback a render would use.
  const cli_support::CommandResult range = run(common + "--sweep d=0.5,2", dir);
  EXPECT_EQ(range.code, 1);
  EXPECT_NE(range.output.find("--sweep 'd=2': 'd' 2 is outside [0, 1]\n"), std::string::npos)
      << range.output;
  // A sheet too large to hold is refused before anything renders (a 300 x 300 sweep took 15 GB
  // and 3 minutes): too many cells, or too many pixels in all.
  std::string values = "Ns=1";
  for (int k = 2; k <= 4097; ++k) values += "," + std::to_string(k);
  const cli_support::CommandResult cells = run(common + "--sweep " + values, dir);
  EXPECT_EQ(cells.code, 1);
  EXPECT_NE(cells.output.find("4097 cell(s) of 16x16 (1048832 pixels) is more than a sheet holds"),
            std::string::npos)
      << cells.output;
  const cli_support::CommandResult pixels = run(
      "lookdev lib.mtl --material tex --spp 1 --no-labels --res 4096x4096 --sweep Ns=1,2,3", dir);
  EXPECT_EQ(pixels.code, 1);
  EXPECT_NE(pixels.output.find("(at most 4096 cells and 33554432 pixels)"), std::string::npos)
      << pixels.output;
  EXPECT_FALSE(fs::exists(dir / "lib-lookdev.exr"));
  // Options of the live modes without them.
  EXPECT_EQ(run(common + "--bind 0.0.0.0", dir).code, 1);
  EXPECT_EQ(run(common + "--max-updates 2", dir).code, 1);
  // A truncated texture is warned about at its map's line in the library.
  writeFile(dir / "damaged.png", "\x89PNG\r\n\x1a\n");
  writeFile(dir / "cut.mtl", "newmtl cut\nKd 1 1 1\nmap_Kd damaged.png\n");
  const cli_support::CommandResult cut =
      run("lookdev cut.mtl --res 16x16 --spp 1 --no-labels -o cut.exr", dir);
  EXPECT_EQ(cut.code, 0) << cut.output;
  EXPECT_NE(cut.output.find("cut.mtl:3: warning: map_Kd 'damaged.png'"), std::string::npos)
      << cut.output;

  const cli_support::CommandResult fine =
      run(common + "--sweep Ns=10,50,200 --sweep 'Kd=1;0.5'", dir);
  EXPECT_EQ(fine.code, 0) << fine.output;
  const std::string warning = "lib.mtl:6: warning: texture 'missing.png' not found";
  const size_t at = fine.output.find(warning);
  EXPECT_NE(at, std::string::npos) << fine.output;
  EXPECT_EQ(fine.output.find(warning, at + 1), std::string::npos) << fine.output;
  EXPECT_EQ(fine.output.find("lib.mtl:2: warning"), std::string::npos) << fine.output;

  // Two sweeps of one key: the second replaced the first's values, labels kept both.
  const cli_support::CommandResult twice = run(common + "--sweep Ns=1,2 --sweep Ns=3,4", dir);
  EXPECT_EQ(twice.code, 1) << twice.output;
  EXPECT_NE(twice.output.find("two sweeps of Ns"), std::string::npos) << twice.output;
  // A Tr sweep of a material with d: d wins (§4.2), the cells were alike.
  writeFile(dir / "tr.mtl", "newmtl t\nKd 0.8 0.2 0.2\nd 1\nillum 2\n");
  const cli_support::CommandResult tr =
      run("lookdev tr.mtl -o tr.exr --res 16x16 --spp 1 -q --sweep Tr=0,0.9", dir);
  EXPECT_EQ(tr.code, 1) << tr.output;
  EXPECT_NE(tr.output.find("the material's d wins over Tr"), std::string::npos) << tr.output;
  // An option of a map the material lacks is a usage error as every other --sweep problem.
  const cli_support::CommandResult lacks =
      run("lookdev tr.mtl -o tr.exr --res 16x16 --spp 1 -q --sweep map_ao.-s=1,2", dir);
  EXPECT_EQ(lacks.code, 1) << lacks.output;
  EXPECT_NE(lacks.output.find("--sweep map_ao.-s: the material has no map_ao statement (material "
                              "'t')"),
            std::string::npos)
      << lacks.output;
  // Also under the two keywords of one map (bump and map_Bump): one axis did nothing.
  for (const char* pair : {"--sweep bump.-bm=0,2 --sweep map_Bump.-bm=0.5,1",
                           "--sweep map_disp.-mm=0,1 --sweep DISP.-MM=1,2"}) {
    const cli_support::CommandResult alias = run(common + pair, dir);
    EXPECT_EQ(alias.code, 1) << pair << "\n" << alias.output;
    EXPECT_NE(alias.output.find("two sweeps of"), std::string::npos) << alias.output;
  }

  // A bump map's options sweep under either keyword (bump and map_Bump are one map, §2.6); the
  // sheet's own preview serves as the height map.
  writeFile(dir / "bumpy.mtl", "newmtl bumpy\nKd 0.7 0.7 0.7\nbump -bm 0.5 heights.png\n");
  ASSERT_EQ(run(common + "--sweep Ns=10,50 -o hsheet.exr --preview heights.png -q", dir).code, 0);
  for (const char* key : {"bump", "map_Bump"}) {
    const cli_support::CommandResult r =
        run(std::string("lookdev bumpy.mtl --res 32x32 --spp 2 --no-labels --ball sphere -o b.exr "
                        "--sweep ") +
                key + ".-bm=0,2",
            dir);
    ASSERT_EQ(r.code, 0) << key << "\n" << r.output;
    std::vector<ExrPart> parts;
    ASSERT_EQ(readExrParts(dir / "b.exr", parts), "");
    ASSERT_EQ(parts.size(), 3u);
    EXPECT_GT(meanAbsDiff(parts[1].image, parts[2].image), 0.002f) << key;
  }
}

// Highlight area: pixels above half the cell's bright end (its 99.5th percentile).
int highlightPixels(const ImageRGBA& img) {
  std::vector<float> l;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      l.push_back(luminance(Vec3f(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2])));
  std::vector<float> sorted = l;
  std::sort(sorted.begin(), sorted.end());
  const float peak = sorted[sorted.size() * 995 / 1000];
  return int(std::count_if(l.begin(), l.end(), [&](float v) { return v > 0.5f * peak; }));
}

TEST(LookdevCli, NsSweepHighlightsShrink) {
  const fs::path dir = freshDir("sweep");
  writeFile(dir / "lib.mtl", "newmtl shiny\nKd 0.02 0.02 0.02\nKs 0.9 0.9 0.9\nNs 10\nillum 2\n");
  // One small bright light in front of the ball, up and to the right, over a dim surround: the
  // highlight is the Phong lobe's footprint.
  ImageRGBA env(128, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x) {
      float* p = env.at(x, y);
      const bool spot = std::abs(x - 115) <= 1 && std::abs(y - 22) <= 1;
      p[0] = p[1] = p[2] = spot ? 400.0f : 0.02f;
      p[3] = 1;
    }
  ASSERT_EQ(writeExr(dir / "spot.exr", env, {}), "");
  auto r =
      run("lookdev lib.mtl --sweep Ns=10,50,200,1000 --ball sphere --no-ground --closeup "
          "--env spot.exr -o ns.exr --res 64x64 --spp 16 -q",
          dir);
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<ExrPart> parts;
  ASSERT_EQ(readExrParts(dir / "ns.exr", parts), "");
  ASSERT_EQ(parts.size(), 5u);
  EXPECT_EQ(parts[3].name, "shiny_Ns=200");
  int previous = 1 << 30;
  for (size_t i = 1; i < parts.size(); ++i) {
    const int area = highlightPixels(parts[i].image);
    EXPECT_LT(area, previous) << parts[i].name;
    previous = area;
  }
  // Two sweeps: a grid, one column per value of the first.
  r =
      run("lookdev lib.mtl --sweep Ns=10,1000 --sweep 'Kd=0.8,0.1,0.1;0.1,0.1,0.8' -o grid.exr "
          "--res 24x24 --spp 2 -q",
          dir);
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(readExrParts(dir / "grid.exr", parts), "");
  ASSERT_EQ(parts.size(), 5u);
  EXPECT_EQ(parts[2].window.y0, parts[1].window.y0);  // Ns=1000 beside Ns=10
  EXPECT_GT(parts[3].window.y0, parts[1].window.y0);  // the second colour below
}

TEST(LookdevCli, TurntableFramesDifferAndCycleBack) {
  const fs::path dir = freshDir("turntable");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.3 0.3 0.3\nKs 0.6 0.6 0.6\nNs 400\nillum 2\n");
  auto r = run("lookdev lib.mtl --turntable 4 -o tt.exr --res 40x40 --spp 4 --no-labels -q", dir);
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<ImageRGBA> frames;
  for (int f = 1; f <= 4; ++f) {
    const fs::path p = dir / fmt::format("tt.{:04d}.exr", f);
    ASSERT_TRUE(fs::exists(p)) << p;
    ASSERT_TRUE(fs::exists(dir / fmt::format("tt.{:04d}.png", f)));
    frames.emplace_back();
    ASSERT_EQ(readExr(p, frames.back()), "");
  }
  for (int f = 1; f < 4; ++f) EXPECT_GT(meanAbsDiff(frames[0], frames[size_t(f)]), 1e-3f) << f;
  // One more step of the turn comes back to the first frame.
  r = run("lookdev lib.mtl --env-rotation 360 -o full.exr --res 40x40 --spp 4 --no-labels -q", dir);
  ASSERT_EQ(r.code, 0) << r.output;
  ImageRGBA full;
  ASSERT_EQ(readExr(dir / "full.exr", full), "");
  EXPECT_LT(meanAbsDiff(frames[0], full), 1e-3f);
}

TEST(LookdevCli, SceneFileLookdevSection) {
  const fs::path dir = freshDir("scene");
  writeFile(dir / "lib.mtl", kThree);
  writeFile(dir / "ld.toml",
            "[lookdev]\nmaterial = \"lib.mtl:green_shiny\"\nball = \"sphere\"\n"
            "[render]\nwidth = 32\nheight = 32\nspp = 4\n");
  auto r = run("render ld.toml -o ld.exr -q", dir);
  ASSERT_EQ(r.code, 0) << r.output;
  ExrContents c;
  ASSERT_EQ(readExrContents(dir / "ld.exr", c), "");
  EXPECT_NE(c.metadata["illum/environment"].find("studio"), std::string::npos);
  EXPECT_GT(meanRgb(c.rgba).y, meanRgb(c.rgba).x);
  // illum info describes the same stage (it read the library as an OBJ and refused it).
  r = run("info ld.toml", dir);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("green_shiny  lib.mtl:5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the lookdev stage's camera"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("studio"), std::string::npos) << r.output;
  r = run("info ld.toml --json", dir);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("\"green_shiny\""), std::string::npos) << r.output;
  writeFile(dir / "bad.toml", "[lookdev]\nmaterial = \"lib.mtl:nope\"\n");
  r = run("render bad.toml -o bad.exr -q", dir);
  EXPECT_EQ(r.code, 2);
  // The scene file's line, and the names there are.
  EXPECT_NE(r.output.find("bad.toml:2: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("has no material 'nope' (it has: red, green_shiny, chrome)"),
            std::string::npos)
      << r.output;
  writeFile(dir / "gone.toml", "[lookdev]\nmaterial = \"gone.mtl:red\"\n");
  r = run("render gone.toml -o gone.exr -q", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("gone.toml:2: cannot read material library"), std::string::npos)
      << r.output;
  // What the stage would ignore is refused at its own line: a camera (it was ignored), a light,
  // an environment colour.
  const struct {
    const char* text;
    const char* says;
  } refused[] = {
      {"[camera]\nfov = 5.0\n", "ext.toml:4: [lookdev] scenes take no [camera]"},
      {"[[light]]\ntype = \"point\"\n", "ext.toml:4: [lookdev] scenes take no [[light]]"},
      {"[environment]\ncolor = [1.0, 0.0, 0.0]\n",
       "ext.toml:5: [lookdev] takes an [environment] map"},
  };
  for (const auto& c : refused) {
    writeFile(dir / "ext.toml", std::string("[lookdev]\nmaterial = \"lib.mtl:red\"\n\n") + c.text);
    r = run("render ext.toml -o ext.exr -q", dir);
    EXPECT_NE(r.code, 0) << c.text;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
  }
}

// illum info on a [lookdev] scene reports the camera the stage renders through: its from, to
// and field of view (stageCameraDesc), not the scene description's default fov and the
// bounds' centre.
TEST(LookdevCli, InfoReportsTheStageCamera) {
  const fs::path dir = freshDir("info_camera");
  writeFile(dir / "lib.mtl", kThree);
  const struct {
    const char* scene;
    const char* says;
  } views[] = {
      {"closeup = true\n[render]\nwidth = 32\nheight = 32\n", "from (0, 2.6, 3.9) to (0, 1.25, 0)"},
      {"[render]\nwidth = 32\nheight = 32\n", "from (0, 2.3, 5) to (0, 0.88, 0)"},
  };
  for (const auto& v : views) {
    writeFile(dir / "ld.toml", std::string("[lookdev]\nmaterial = \"lib.mtl:red\"\n") + v.scene);
    const auto r = run("info ld.toml", dir);
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find(v.says), std::string::npos) << r.output;
  }
  EXPECT_NE(run("info ld.toml", dir).output.find(", fov 28 deg\n"), std::string::npos);
  writeFile(dir / "ld.toml", "[lookdev]\nmaterial = \"lib.mtl:red\"\ncloseup = true\n");
  EXPECT_NE(run("info ld.toml", dir).output.find(", fov 22 deg\n"), std::string::npos);
  // A portrait cell with the reference balls: the field of view the stage widened to fit them.
  writeFile(dir / "tall.toml",
            "[lookdev]\nmaterial = \"lib.mtl:red\"\ncheck = true\n[render]\nwidth = 24\n"
            "height = 32\n");
  StageOptions o;
  o.width = 24;
  o.height = 32;
  o.geometry.check = true;
  const CameraDesc want = stageCameraDesc(o);
  ASSERT_GT(want.fov, 34.0f);
  const auto r = run("info tall.toml --json >tall.json", dir);
  ASSERT_EQ(r.code, 0) << r.output;
  Json report;
  ASSERT_EQ(Json::parse(readFile(dir / "tall.json"), report), "");
  const Json* cam = report.find("camera");
  ASSERT_NE(cam, nullptr);
  EXPECT_NEAR(cam->find("fov")->number(), want.fov, 1e-4);
  EXPECT_FALSE(cam->find("auto")->boolean(true));
  const auto& to = cam->find("target")->items();
  ASSERT_EQ(to.size(), 3u);
  EXPECT_NEAR(to[1].number(), want.to->y, 1e-6);
  EXPECT_NEAR(to[2].number(), want.to->z, 1e-6);
  const auto& from = cam->find("position")->items();
  EXPECT_NEAR(from[1].number(), want.from->y, 1e-5);
  EXPECT_NEAR(from[2].number(), want.from->z, 1e-5);
}

// A running `illum lookdev ...` with stderr in `log`.
pid_t spawnLogged(const fs::path& cwd, const fs::path& log, const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(ILLUM_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(ILLUM_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Waits until `what` appears `n` times in the log (at most 60 s).
bool waitFor(const fs::path& log, const std::string& what, size_t n) {
  for (int i = 0; i < 1200; ++i) {
    if (count(readFile(log), what) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

int stopAndWait(pid_t pid) {
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A connection to the --serve server on 127.0.0.1:`port` that has sent `GET path`; -1 when it
// cannot connect. Reads time out after `timeoutSeconds`.
int openRequest(int port, const std::string& path, int timeoutSeconds = 10) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{timeoutSeconds, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  const std::string request =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) != ssize_t(request.size())) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// The whole answer (status line, headers, body) to `GET path`; "" on a failure or timeout.
std::string httpGet(int port, const std::string& path) {
  const int fd = openRequest(port, path);
  if (fd < 0) return {};
  std::string answer;
  char buf[4096];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) answer.append(buf, size_t(n));
  const bool complete = n == 0;
  ::close(fd);
  return complete ? answer : std::string();
}

// The port in the log's "serving http://127.0.0.1:PORT/" line; 0 when there is none.
int servedPort(const fs::path& log) {
  std::smatch m;
  const std::string text = readFile(log);
  if (!std::regex_search(text, m, std::regex("serving http://127\\.0\\.0\\.1:([0-9]+)/"))) return 0;
  return std::stoi(m[1]);
}

// A code point of the Basic Multilingual Plane in UTF-8.
std::string utf8(unsigned code) {
  if (code < 0x80) return std::string(1, char(code));
  if (code < 0x800) return {char(0xC0 | (code >> 6)), char(0x80 | (code & 0x3F))};
  return {char(0xE0 | (code >> 12)), char(0x80 | ((code >> 6) & 0x3F)), char(0x80 | (code & 0x3F))};
}

// The JSON string value of "key" in `json` decoded (the escapes the live mode writes), or
// nullopt when the key or the string's end is missing: a check that the JSON reads back.
std::optional<std::string> jsonStringField(const std::string& json, const std::string& key) {
  const std::string start = "\"" + key + "\":\"";
  size_t i = json.find(start);
  if (i == std::string::npos) return std::nullopt;
  std::string value;
  for (i += start.size(); i < json.size(); ++i) {
    const char c = json[i];
    if (c == '"') return value;
    if (c != '\\') {
      value += c;
      continue;
    }
    if (++i >= json.size()) return std::nullopt;
    const char e = json[i];
    if (e == 'n')
      value += '\n';
    else if (e == 'u' && i + 4 < json.size()) {
      const unsigned code = unsigned(std::stoul(json.substr(i + 1, 4), nullptr, 16));
      value += utf8(code);
      i += 4;
    } else {
      value += e;
    }
  }
  return std::nullopt;
}

// A running lookdev that a test which stops early (a failed ASSERT) does not leave running.
struct SpawnedLookdev {
  pid_t pid;
  ~SpawnedLookdev() {
    if (pid > 0) stop();
  }
  int stop() { return stopAndWait(std::exchange(pid, 0)); }
};

TEST(LookdevCli, WatchReRendersKeepsTheBvhAndSurvivesABrokenMtl) {
  const fs::path dir = freshDir("watch");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\nillum 1\n");
  const fs::path log = dir / "log.txt";
  const pid_t pid = spawnLogged(
      dir, log, {"lookdev", "lib.mtl", "--watch", "-o", "w.exr", "--res", "32x32", "--spp", "4"});
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  ImageRGBA first, second, third;
  ASSERT_EQ(readExr(dir / "w.exr", first), "");
  EXPECT_NE(readFile(log).find("BVH builds 1"), std::string::npos) << readFile(log);

  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.1 0.8\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 2)) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", second), "");
  EXPECT_GT(meanRgb(first).x, meanRgb(first).z);
  EXPECT_GT(meanRgb(second).z, meanRgb(second).x);
  EXPECT_NE(readFile(log).find("reloaded 'm': BVH builds 1 (kept), texture loads 0 (kept)"),
            std::string::npos)
      << readFile(log);

  // A broken MTL: the error with file:line, the last image kept.
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.1 0.8\nNs abc\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "the MTL is broken", 1)) << readFile(log);
  EXPECT_NE(readFile(log).find("lib.mtl:3:"), std::string::npos) << readFile(log);
  ImageRGBA kept;
  ASSERT_EQ(readExr(dir / "w.exr", kept), "");
  EXPECT_EQ(meanAbsDiff(kept, second), 0.0f);

  // Fixed: it recovers.
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.8 0.1\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 3)) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", third), "");
  EXPECT_GT(meanRgb(third).y, meanRgb(third).z);
  EXPECT_EQ(stopAndWait(pid), 0);
  EXPECT_EQ(count(readFile(log), "BVH builds 1 (kept)"), 2u) << readFile(log);
}

// --progress json works as in illum render (issue #10): every stderr line an event, the start,
// each diagnostic as a warning with file and line, and the summary; --watch adds its loads,
// passes and restarts, and a broken MTL is one error event listing the errors.
TEST(LookdevCli, ProgressJsonGivesRendersEvents) {
  using json_events::countEvents;
  using json_events::firstEvent;
  using json_events::jsonLines;
  const fs::path dir = freshDir("progress_json");
  writeFile(dir / "lib.mtl",
            "newmtl a\nKd 0.8 0.1 0.1\nillum 1\n\nnewmtl b\nKd 0.5 0.5 0.5\nmap_Kd gone.png\n");
  const cli_support::CommandResult once =
      run("lookdev lib.mtl -o s.exr --res 16x16 --spp 2 --progress json", dir);
  ASSERT_EQ(once.code, 0) << once.output;
  std::vector<Json> events = jsonLines(once.output);
  const Json* start = firstEvent(events, "start");
  ASSERT_NE(start, nullptr) << once.output;
  EXPECT_EQ(start->find("command")->string(), "lookdev");
  EXPECT_EQ(start->find("cells")->compactDump(), R"(["a","b"])");
  EXPECT_EQ(start->find("spp")->number(), 2);
  bool sawMap = false;
  for (const Json& e : events)
    if (e.find("event")->string() == "warning" && e.find("line") && e.find("line")->number() == 7 &&
        e.find("file")->string().find("lib.mtl") != std::string::npos)
      sawMap = true;
  EXPECT_TRUE(sawMap) << "the missing map's warning at lib.mtl:7\n" << once.output;
  const Json* summary = firstEvent(events, "summary");
  ASSERT_NE(summary, nullptr) << once.output;
  EXPECT_NE(summary->find("wrote")->compactDump().find("s.exr"), std::string::npos);
  EXPECT_NE(summary->find("wrote")->compactDump().find("s.png"), std::string::npos);
  EXPECT_EQ(summary->find("samples")->number(), 2 * 16 * 16 * 2);
  EXPECT_GE(summary->find("threads")->number(), 1);
  EXPECT_GE(summary->find("warnings")->number(), 1);
  EXPECT_EQ(countEvents(events, "message"), 0u) << once.output;

  // --watch: its start, the load, one event per pass written, the render's summary; an edit
  // that breaks the MTL, then its fix.
  writeFile(dir / "one.mtl", "newmtl m\nKd 0.8 0.1 0.1\nillum 1\n");
  const fs::path log = dir / "log.txt";
  SpawnedLookdev live{spawnLogged(dir, log,
                                  {"lookdev", "one.mtl", "--watch", "-o", "w.exr", "--res", "16x16",
                                   "--spp", "4", "--progress", "json"})};
  ASSERT_TRUE(waitFor(log, "\"event\":\"summary\"", 1)) << readFile(log);
  writeFile(dir / "one.mtl", "newmtl m\nKd 0.1 0.1 0.8\nNs abc\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "the MTL is broken", 1)) << readFile(log);
  writeFile(dir / "one.mtl", "newmtl m\nKd 0.1 0.8 0.1\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "\"event\":\"summary\"", 2)) << readFile(log);
  EXPECT_EQ(live.stop(), 0);
  events = jsonLines(readFile(log));
  start = firstEvent(events, "start");
  ASSERT_NE(start, nullptr) << readFile(log);
  EXPECT_EQ(start->find("live")->string(), "watch");
  EXPECT_EQ(start->find("material")->string(), "m");
  EXPECT_EQ(countEvents(events, "start"), 1u);
  EXPECT_EQ(countEvents(events, "load"), 2u) << readFile(log);
  const Json* pass = firstEvent(events, "pass");
  ASSERT_NE(pass, nullptr) << readFile(log);
  const int passes = int(pass->find("passes")->number());
  EXPECT_GE(passes, 2);
  EXPECT_EQ(countEvents(events, "pass"), size_t(2 * passes)) << readFile(log);
  const Json* broken = nullptr;
  for (const Json& e : events)
    if (e.find("level") && e.find("level")->string() == "error") broken = &e;
  ASSERT_NE(broken, nullptr) << readFile(log);
  EXPECT_NE(broken->find("text")->string().find("keeping the last image"), std::string::npos);
  ASSERT_NE(broken->find("errors"), nullptr) << readFile(log);
  EXPECT_NE(broken->find("errors")->compactDump().find("one.mtl:3:"), std::string::npos)
      << readFile(log);
}

std::string chromium() {
  for (const char* c : {"chromium", "chromium-browser"}) {
    const std::string cmd = std::string("command -v ") + c + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return c;
  }
  return {};
}

// The DOM of the page after `ms` of real time in headless Chromium.
std::string dumpDom(const std::string& browser, const std::string& url, int ms) {
  const std::string cmd = browser +
                          " --headless --no-sandbox --disable-gpu --no-first-run "
                          "--disable-extensions --timeout=" +
                          std::to_string(ms) + " --dump-dom '" + url + "' 2>/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

int attribute(const std::string& dom, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex(pattern))) return -1;
  return std::stoi(m[1]);
}

TEST(LookdevCli, ServedPageRefinesSwapsOnEditAndShowsErrors) {
  const std::string browser = chromium();
  if (browser.empty())
    GTEST_SKIP() << "chromium is not installed (tools/install-deps.sh installs it)";
  if (dumpDom(browser, "data:text/html,<p id=ok>ok</p>", 3000).find("id=\"ok\"") ==
      std::string::npos)
    GTEST_SKIP() << "headless chromium cannot run here";
  const fs::path dir = freshDir("serve");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\nillum 1\n");
  const fs::path log = dir / "log.txt";
  const pid_t pid = spawnLogged(
      dir, log,
      {"lookdev", "lib.mtl", "--serve", "0", "-o", "s.exr", "--res", "32x32", "--spp", "4"});
  ASSERT_TRUE(waitFor(log, "wrote s.exr", 1)) << readFile(log);
  std::smatch m;
  const std::string text = readFile(log);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("serving (http://127\\.0\\.0\\.1:[0-9]+/)")))
      << text;
  const std::string url = m[1];

  const std::string dom = dumpDom(browser, url, 3000);
  ASSERT_NE(dom.find("id=\"image\""), std::string::npos) << dom;
  const int v1 = attribute(dom, "src=\"/image.png\\?v=([0-9]+)\"");
  EXPECT_GT(v1, 0) << dom;
  EXPECT_NE(dom.find("Kd 0.8 0.1 0.1"), std::string::npos) << "the parameters beside the image";
  EXPECT_NE(dom.find("id=\"exposure\""), std::string::npos);
  EXPECT_EQ(dom.find("http://"), std::string::npos) << "no external URL";

  // One page open while the MTL is edited: the pushed event swaps the image.
  std::thread edit([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.1 0.8\nillum 1\n");
  });
  const std::string live = dumpDom(browser, url + "?hold=5000", 15000);
  edit.join();
  const int v2 = attribute(live, "src=\"/image.png\\?v=([0-9]+)\"");
  EXPECT_GT(v2, v1) << live;
  EXPECT_NE(live.find("Kd 0.1 0.1 0.8"), std::string::npos) << live;

  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.1 0.8\nNs abc\n");
  ASSERT_TRUE(waitFor(log, "the MTL is broken", 1)) << readFile(log);
  const std::string broken = dumpDom(browser, url, 3000);
  EXPECT_NE(broken.find("lib.mtl:3:"), std::string::npos) << broken;
  EXPECT_EQ(stopAndWait(pid), 0);
}

// --serve's address problems say what is wrong: a port in use says so, an empty --bind is a
// usage error.
TEST(LookdevCli, ServeSaysWhyItCannotListen) {
  const fs::path dir = freshDir("serve_busy");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\n");
  const int busy = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(busy, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ASSERT_EQ(::bind(busy, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(busy, 1), 0);
  socklen_t length = sizeof a;
  ASSERT_EQ(::getsockname(busy, reinterpret_cast<sockaddr*>(&a), &length), 0);
  const int port = ntohs(a.sin_port);
  const cli_support::CommandResult r = cli_support::runWith(
      "timeout 20",
      fmt::format("lookdev lib.mtl --serve {} -o s.exr --res 16x16 --spp 1 --max-updates 1", port),
      dir);
  ::close(busy);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(
      r.output.find(fmt::format("cannot listen on 127.0.0.1:{}: Address already in use", port)),
      std::string::npos)
      << r.output;
  EXPECT_EQ(run("lookdev lib.mtl --serve 0 --bind '' -o s.exr --res 16x16 --spp 1", dir).code, 1);
}

// An MTL comment is file text in the page's inline script: "</script>" in it must not end the
// script (script injection), and the state must still read back as the same text.
TEST(LookdevCli, ServedPageEscapesFileTextInItsScript) {
  const fs::path dir = freshDir("serve_escape");
  const std::string comment = "# </script><script>alert(1)</script> & <!-- \u2028";
  writeFile(dir / "x.mtl", "newmtl a\n" + comment + "\nKd 0.8 0.2 0.2\n");
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(
      dir, log,
      {"lookdev", "x.mtl", "--serve", "0", "-o", "x.exr", "--res", "16x16", "--spp", "1"})};
  ASSERT_TRUE(waitFor(log, "wrote x.exr", 1)) << readFile(log);
  const int port = servedPort(log);
  ASSERT_GT(port, 0) << readFile(log);
  const std::string page = httpGet(port, "/");
  ASSERT_NE(page.find("200 OK"), std::string::npos) << page;
  EXPECT_EQ(page.find("<script>alert"), std::string::npos) << page;
  EXPECT_EQ(count(page, "</script>"), 1u) << "only the page's own script ends";
  EXPECT_EQ(page.find("<!-- "), std::string::npos) << page;
  EXPECT_EQ(page.find("\u2028"), std::string::npos) << page;
  const size_t from = page.find("show({"), to = page.find(");  // the state when");
  ASSERT_TRUE(from != std::string::npos && to != std::string::npos) << page;
  const std::string state = page.substr(from + 5, to - from - 5);
  EXPECT_EQ(state.find('<'), std::string::npos) << state;
  const std::optional<std::string> parameters = jsonStringField(state, "parameters");
  ASSERT_TRUE(parameters) << state;
  EXPECT_NE(parameters->find(comment), std::string::npos) << *parameters;
  EXPECT_EQ(jsonStringField(state, "material"), std::optional<std::string>("a")) << state;
  // In a browser: the script ran (the material's name is shown) and the comment is text.
  const std::string browser = chromium();
  if (!browser.empty()) {
    const std::string dom = dumpDom(browser, fmt::format("http://127.0.0.1:{}/", port), 3000);
    if (!dom.empty()) {
      EXPECT_NE(dom.find("<h1 id=\"material\">a</h1>"), std::string::npos) << dom;
      EXPECT_NE(dom.find("&lt;/script&gt;&lt;script&gt;alert(1)"), std::string::npos) << dom;
    }
  }
  EXPECT_EQ(lookdev.stop(), 0);
}

// Before the first image there is none to keep: a library that cannot be read or a material it
// does not have ends --watch and --serve at once, with the one-shot command's message and exit
// code (they waited forever, even with --max-updates 1).
TEST(LookdevCli, LiveModesEndWhenTheFirstLoadFails) {
  const fs::path dir = freshDir("live_first_load");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\n");
  const std::string common = " -o w.exr --res 16x16 --spp 1";
  const cli_support::CommandResult once = run("lookdev lib.mtl --material nope" + common, dir);
  EXPECT_EQ(once.code, 2);
  const std::string unknown = "illum lookdev: error: lib.mtl has no material 'nope' (it has: m)\n";
  EXPECT_NE(once.output.find(unknown), std::string::npos) << once.output;
  for (const std::string mode : {" --watch", " --serve 0"}) {
    // (`timeout`: without the fix they never end.)
    const cli_support::CommandResult missing = cli_support::runWith(
        "timeout 20", "lookdev missing.mtl" + mode + " --max-updates 1" + common, dir);
    EXPECT_EQ(missing.code, 2) << mode << '\n' << missing.output;
    EXPECT_NE(
        missing.output.find(
            "illum lookdev: error: cannot read material library 'missing.mtl': no such file\n"),
        std::string::npos)
        << missing.output;
    EXPECT_EQ(missing.output.find("keeping the last image"), std::string::npos) << missing.output;
    const cli_support::CommandResult wrong = cli_support::runWith(
        "timeout 20", "lookdev lib.mtl --material nope" + mode + " --max-updates 1" + common, dir);
    EXPECT_EQ(wrong.code, 2) << mode << '\n' << wrong.output;
    EXPECT_NE(wrong.output.find(unknown), std::string::npos) << wrong.output;
  }
  EXPECT_FALSE(fs::exists(dir / "w.exr"));
}

// A constant grey lat-long map of `level`, saved as editors do (written beside, then renamed).
void writeConstantMap(const fs::path& p, Vec3f level) {
  ImageRGBA map(32, 16);
  for (int y = 0; y < map.height; ++y)
    for (int x = 0; x < map.width; ++x) {
      float* px = map.at(x, y);
      px[0] = level.x, px[1] = level.y, px[2] = level.z, px[3] = 1;
    }
  const fs::path tmp = p.parent_path() / ("tmp-" + p.filename().string());
  ASSERT_EQ(writeExr(tmp, map, {}), "");
  fs::rename(tmp, p);
}

// README: a change to the --env map restarts with the new map; one that cannot be read gives
// the error (the file named) and keeps the last image. The map was read only at the start: the
// log said reloaded, the image stayed the same.
TEST(LookdevCli, WatchReloadsAChangedEnvironmentMap) {
  const fs::path dir = freshDir("watch_env");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.8 0.8\nillum 1\n");
  writeConstantMap(dir / "env.exr", Vec3f(0.5f));
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(dir, log,
                                     {"lookdev", "lib.mtl", "--watch", "--env", "env.exr", "-o",
                                      "w.exr", "--res", "16x16", "--spp", "4"})};
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  ImageRGBA dim, bright, kept, again;
  ASSERT_EQ(readExr(dir / "w.exr", dim), "");

  writeConstantMap(dir / "env.exr", Vec3f(2.0f));
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 2)) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", bright), "");
  EXPECT_GT(meanRgb(bright).y, 3.0f * meanRgb(dim).y);
  EXPECT_NE(readFile(log).find("reloaded the environment map env.exr"), std::string::npos)
      << readFile(log);

  fs::remove(dir / "env.exr");
  ASSERT_TRUE(waitFor(log, "the environment map is broken; keeping the last image", 1))
      << readFile(log);
  const std::string text = readFile(log);
  EXPECT_TRUE(std::regex_search(
      text, std::regex("the environment map is broken; keeping the last image:\n[^\n]*env\\.exr")))
      << text;
  ASSERT_EQ(readExr(dir / "w.exr", kept), "");
  EXPECT_EQ(meanAbsDiff(kept, bright), 0.0f);

  writeConstantMap(dir / "env.exr", Vec3f(0.5f));
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 3)) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", again), "");
  EXPECT_LT(meanAbsDiff(again, dim), 1e-4f);
  EXPECT_EQ(lookdev.stop(), 0);
}

// A map deleted while watched renders without it (with the warning); saved again, it restarts
// the render with the map. The missing file was no longer watched, so its return went unseen.
// README (#10): a material-only edit keeps the BVH and unchanged textures, also for a
// displaced ball; a map file saved again is read again. Every reload re-read the maps, and a
// displaced material rebuilt its BVH at each Kd edit.
TEST(LookdevCli, WatchKeepsTexturesAndTheDisplacedBvhOnAMaterialEdit) {
  const fs::path dir = freshDir("watch_keep_maps");
  writeConstantMap(dir / "t.exr", Vec3f(0.8f, 0.05f, 0.05f));
  writeConstantMap(dir / "h.exr", Vec3f(0.5f));
  const auto library = [&](const char* kd) {
    writeFile(dir / "lib.mtl", fmt::format("newmtl m\nKd {}\nmap_Kd t.exr\nillum 1\n"
                                           "disp -mm 0 0.05 h.exr\n",
                                           kd));
  };
  library("1 1 1");
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(
      dir, log, {"lookdev", "lib.mtl", "--watch", "-o", "w.exr", "--res", "16x16", "--spp", "2"})};
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  library("0.5 0.5 0.5");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 2)) << readFile(log);
  library("0.25 0.25 0.25");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 3)) << readFile(log);
  // (A displaced ball builds twice at the start: the stage, then the displaced mesh.)
  EXPECT_EQ(count(readFile(log), "reloaded 'm': BVH builds 2 (kept), texture loads 1 (kept)"), 2u)
      << readFile(log);
  writeConstantMap(dir / "t.exr", Vec3f(0.05f, 0.8f, 0.05f));
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 4)) << readFile(log);
  EXPECT_NE(readFile(log).find("texture loads 2 (reloaded)"), std::string::npos) << readFile(log);
  EXPECT_EQ(lookdev.stop(), 0);
}

// With --progress json a broken MTL reaches the --serve page as it does without: the error
// event went to stderr only, and the page's state kept "error": "".
TEST(LookdevCli, ServedPageShowsABrokenMtlWithJsonProgress) {
  const fs::path dir = freshDir("serve_json_error");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\nillum 1\n");
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(dir, log,
                                     {"lookdev", "lib.mtl", "--serve", "0", "-o", "w.exr", "--res",
                                      "16x16", "--spp", "2", "--progress", "json"})};
  ASSERT_TRUE(waitFor(log, "\"event\":\"summary\"", 1)) << readFile(log);
  std::smatch m;
  const std::string text = readFile(log);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)/"))) << text;
  const int port = std::stoi(m[1]);
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.1 0.1\nillum 1\n");
  ASSERT_TRUE(waitFor(log, "the MTL is broken", 1)) << readFile(log);
  std::string state;
  for (int i = 0; i < 100 && state.find("lib.mtl:2") == std::string::npos; ++i) {
    state = httpGet(port, "/state.json");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_NE(state.find("lib.mtl:2"), std::string::npos) << state;
  EXPECT_EQ(lookdev.stop(), 0);
}

// The page shows the --preview file: a JPEG is sent as image/jpeg (it was labelled image/png),
// and a TIFF, which browsers do not show, is refused for --serve.
TEST(LookdevCli, ServedImageHasItsOwnTypeAndTiffIsRefused) {
  const fs::path dir = freshDir("serve_types");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\nillum 1\n");
  const cli_support::CommandResult tiff =
      run("lookdev lib.mtl --serve 0 --preview p.tif -o w.exr --res 16x16 --spp 1", dir);
  EXPECT_EQ(tiff.code, 1) << tiff.output;
  EXPECT_NE(tiff.output.find("--serve shows --preview p.tif in a browser: use .png or .jpg"),
            std::string::npos)
      << tiff.output;
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(dir, log,
                                     {"lookdev", "lib.mtl", "--serve", "0", "--preview", "p.jpg",
                                      "-o", "w.exr", "--res", "16x16", "--spp", "2"})};
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  const int port = servedPort(log);
  ASSERT_GT(port, 0) << readFile(log);
  const std::string answer = httpGet(port, "/image.png");
  EXPECT_NE(answer.find("Content-Type: image/jpeg"), std::string::npos) << answer.substr(0, 200);
  EXPECT_NE(answer.find("\xff\xd8\xff"), std::string::npos) << "a JPEG body";
  EXPECT_EQ(lookdev.stop(), 0);
}

// How many .tx files `dir` holds.
int txFiles(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) n += e.path().extension() == ".tx";
  return n;
}

// The .tx files `dir` holds.
std::set<fs::path> txPaths(const fs::path& dir) {
  std::set<fs::path> paths;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".tx") paths.insert(e.path());
  return paths;
}

// The Compression tag (259) of a little-endian TIFF's first directory: 1 none, 8 deflate; -1
// when the file is no such TIFF.
int tiffCompression(const fs::path& path) {
  const std::string b = readFile(path);
  auto u16 = [&](size_t at) {
    return at + 2 <= b.size() ? int(uint8_t(b[at]) | uint8_t(b[at + 1]) << 8) : -1;
  };
  auto u32 = [&](size_t at) {
    return at + 4 <= b.size() ? uint32_t(u16(at)) | uint32_t(u16(at + 2)) << 16 : 0u;
  };
  if (b.compare(0, 4, std::string("II*\0", 4)) != 0) return -1;
  const size_t ifd = u32(4);
  const int entries = u16(ifd);
  for (int i = 0; i < entries; ++i) {
    const size_t e = ifd + 2 + 12 * size_t(i);
    if (u16(e) == 259) return u16(e + 8);
  }
  return -1;
}

// Each save of a watched map is converted to a new .tx (the cache is keyed by content): the
// one this session made for the previous content is removed once the new one is in use, and
// entries another render made are kept. A hundred saves left a hundred files. --watch writes
// its .tx uncompressed (the conversion is faster); other renders deflate theirs.
TEST(LookdevCli, WatchRemovesTheTxASavedMapSupersedes) {
  const fs::path dir = freshDir("watch_tx_cleanup");
  const fs::path cache = dir / "cache";
  setenv("ILLUM_TEXTURE_CACHE", cache.c_str(), 1);
  writeFile(dir / "lib.mtl", "newmtl m\nKd 1 1 1\nmap_Kd t.exr\nillum 1\n");
  writeConstantMap(dir / "t.exr", Vec3f(0.8f, 0.05f, 0.05f));
  // Another render's entry (red).
  ASSERT_EQ(run("lookdev lib.mtl -o one.exr --res 16x16 --spp 1 -q", dir).code, 0);
  EXPECT_EQ(txFiles(cache), 1);
  const std::set<fs::path> redTx = txPaths(cache);
  ASSERT_EQ(redTx.size(), 1u);
  EXPECT_EQ(tiffCompression(*redTx.begin()), 8);
  writeConstantMap(dir / "t.exr", Vec3f(0.05f, 0.8f, 0.05f));  // green
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(
      dir, log, {"lookdev", "lib.mtl", "--watch", "-o", "w.exr", "--res", "16x16", "--spp", "2"})};
  unsetenv("ILLUM_TEXTURE_CACHE");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  EXPECT_EQ(txFiles(cache), 2);
  for (const fs::path& tx : txPaths(cache))
    EXPECT_EQ(tiffCompression(tx), redTx.count(tx) ? 8 : 1) << tx;
  writeConstantMap(dir / "t.exr", Vec3f(0.05f, 0.05f, 0.8f));  // blue: green's is removed
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 2)) << readFile(log);
  EXPECT_EQ(txFiles(cache), 2);
  EXPECT_NE(readFile(log).find("texture loads 2 (reloaded); 1 superseded .tx removed"),
            std::string::npos)
      << readFile(log);
  ImageRGBA blue;
  ASSERT_EQ(readExr(dir / "w.exr", blue), "");
  EXPECT_GT(meanRgb(blue).z, 1.5f * meanRgb(blue).y);
  writeConstantMap(dir / "t.exr", Vec3f(0.8f, 0.05f, 0.05f));  // red again: blue's is removed
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 3)) << readFile(log);
  EXPECT_EQ(txFiles(cache), 1);
  ImageRGBA red;
  ASSERT_EQ(readExr(dir / "w.exr", red), "");
  EXPECT_GT(meanRgb(red).x, 1.5f * meanRgb(red).y);
  EXPECT_EQ(lookdev.stop(), 0);
  // Red's .tx, kept, is still the one a render finds.
  setenv("ILLUM_TEXTURE_CACHE", cache.c_str(), 1);
  const cli_support::CommandResult again =
      run("lookdev lib.mtl -o two.exr --res 16x16 --spp 1 --progress lines", dir);
  unsetenv("ILLUM_TEXTURE_CACHE");
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(txFiles(cache), 1);
}

TEST(LookdevCli, WatchSeesADeletedTextureComeBack) {
  const fs::path dir = freshDir("watch_texture");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 1 1 1\nmap_Kd t.exr\nillum 1\n");
  writeConstantMap(dir / "t.exr", Vec3f(0.8f, 0.05f, 0.05f));
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(
      dir, log, {"lookdev", "lib.mtl", "--watch", "-o", "w.exr", "--res", "16x16", "--spp", "4"})};
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 1)) << readFile(log);
  ImageRGBA red, white, back;
  ASSERT_EQ(readExr(dir / "w.exr", red), "");
  EXPECT_GT(meanRgb(red).x, 1.5f * meanRgb(red).y);

  fs::remove(dir / "t.exr");
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 2)) << readFile(log);
  EXPECT_NE(readFile(log).find("texture 't.exr' not found"), std::string::npos) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", white), "");
  EXPECT_LT(meanRgb(white).x, 1.2f * meanRgb(white).y);

  writeConstantMap(dir / "t.exr", Vec3f(0.8f, 0.05f, 0.05f));
  ASSERT_TRUE(waitFor(log, "wrote w.exr", 3)) << readFile(log);
  ASSERT_EQ(readExr(dir / "w.exr", back), "");
  EXPECT_LT(meanAbsDiff(back, red), 1e-4f);
  EXPECT_EQ(lookdev.stop(), 0);
}

// The answer's status line and headers on `fd` (up to the blank line); "" on a timeout.
std::string readHead(int fd) {
  std::string head;
  char c;
  while (head.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) head += c;
  return head.find("\r\n\r\n") == std::string::npos ? std::string() : head;
}

// How many of `n` new /events streams are answered 200 and 503 (the others time out); the
// streams stay open in `fds`.
std::pair<int, int> openEventStreams(int port, int n, std::vector<int>& fds) {
  int open = 0, refused = 0;
  for (int i = 0; i < n; ++i) {
    const int fd = openRequest(port, "/events", 3);
    if (fd < 0) continue;
    fds.push_back(fd);
    const std::string head = readHead(fd);
    open += head.rfind("HTTP/1.1 200", 0) == 0;
    refused += head.rfind("HTTP/1.1 503", 0) == 0;
  }
  return {open, refused};
}

void closeAll(std::vector<int>& fds) {
  for (int fd : fds) ::close(fd);
  fds.clear();
}

// Every open /events stream holds one of cpp-httplib's worker threads (8 by default): with
// eight open, the page was never answered. Now the streams past a cap are refused (503) at
// once, the page is answered, and closed streams give their places back.
TEST(LookdevCli, ServedPageStaysReachableWithManyEventStreams) {
  const fs::path dir = freshDir("serve_streams");
  writeFile(dir / "lib.mtl", "newmtl m\nKd 0.8 0.1 0.1\n");
  const fs::path log = dir / "log.txt";
  SpawnedLookdev lookdev{spawnLogged(
      dir, log,
      {"lookdev", "lib.mtl", "--serve", "0", "-o", "s.exr", "--res", "16x16", "--spp", "1"})};
  ASSERT_TRUE(waitFor(log, "wrote s.exr", 1)) << readFile(log);
  const int port = servedPort(log);
  ASSERT_GT(port, 0) << readFile(log);
  std::vector<int> streams;
  const auto [open, refused] = openEventStreams(port, 24, streams);
  EXPECT_GT(open, 8);
  EXPECT_GT(refused, 0);
  EXPECT_EQ(open + refused, 24);
  EXPECT_NE(httpGet(port, "/").find("<title>illum lookdev</title>"), std::string::npos);
  EXPECT_NE(httpGet(port, "/state.json").find("\"version\":"), std::string::npos);

  closeAll(streams);
  bool released = false;  // (a closed client is noticed at the next keep-alive, 500 ms)
  for (int attempt = 0; attempt < 15 && !released; ++attempt) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    released = openEventStreams(port, open, streams).first == open;
    closeAll(streams);
  }
  EXPECT_TRUE(released);
  EXPECT_EQ(lookdev.stop(), 0);
}

}  // namespace
}  // namespace illum
