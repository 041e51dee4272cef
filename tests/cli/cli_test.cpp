// The commands of README run as a user would: exit codes, messages, files written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "app/host_name.h"
#include "cli_support.h"
#include "core/version.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using namespace cli_support;

const char* kBox =
    "mtllib box.mtl\nusemtl red\n"
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 5 8 4\nf 2 3 7 6\nf 4 8 7 3\nf 1 2 6 5\n";

TEST(Cli, HelpDocumentsEveryFlagAndExitCodes) {
  CommandResult top = run("--help");
  EXPECT_EQ(top.code, 0);
  for (const char* s : {"render", "info", "compare", "merge", "Exit codes"})
    EXPECT_NE(top.output.find(s), std::string::npos) << s;
  CommandResult r = run("render --help");
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--output",
                           "--spp",
                           "--res",
                           "--seed",
                           "--threads",
                           "--max-depth",
                           "--set",
                           "--preview",
                           "--strict",
                           "--quiet",
                           "--progress",
                           "--search-path",
                           "--half",
                           "--crop",
                           "--tile",
                           "--samples",
                           "--aov",
                           "--write-every",
                           "--time-limit",
                           "--noise-threshold",
                           "--adaptive-min-spp",
                           "--clamp-indirect",
                           "--pass-spp",
                           "--sampler",
                           "--resume",
                           "--keep-checkpoint"})
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag;
  EXPECT_EQ(run("--version").code, 0);
}

// Repeatable options take one value per use, so they may come before the positional
// argument: `render --set render.spp=1 scene.toml` said "scene is required" (the --set took
// the scene's name too), as did `lookdev --material red lib.mtl`.
TEST(Cli, RepeatableOptionsMayComeBeforeThePositional) {
  TempDir dir;
  dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  dir.write("lib.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
  for (const char* args :
       {"render --set render.spp=1 --set render.width=8 --set render.height=8 --search-path . "
        "t.obj "
        "-o a.exr -q --no-preview",
        "info --search-path . --set render.spp=2 t.obj",
        "lookdev --material red --search-path . lib.mtl -o l.exr --res 8x8 --spp 1 -q",
        "lookdev --sweep Ns=1,2 lib.mtl -o s.exr --res 8x8 --spp 1 -q"}) {
    const CommandResult r = run(args, dir.path());
    EXPECT_EQ(r.code, 0) << args << "\n" << r.output;
  }
  // Two values after one --set are no longer both taken: the second is a stray argument.
  EXPECT_EQ(run("render t.obj --set render.spp=1 render.width=8 -o b.exr -q", dir.path()).code, 1);
}

TEST(Cli, UsageErrorsExitWithOne) {
  EXPECT_EQ(run("").code, 1);
  EXPECT_EQ(run("render").code, 1);
  EXPECT_EQ(run("render x.obj --no-such-flag").code, 1);
  TempDir dir;
  dir.write("box.obj", kBox);
  CommandResult res = run("render box.obj --res 12by3", dir.path());
  EXPECT_EQ(res.code, 1);
  EXPECT_NE(res.output.find("WxH"), std::string::npos);
  CommandResult set = run("render box.obj --set render.bogus=3", dir.path());
  EXPECT_EQ(set.code, 1);
  EXPECT_NE(set.output.find("render.bogus"), std::string::npos) << set.output;
  EXPECT_EQ(run("render box.obj --set noequals", dir.path()).code, 1);
  // A shorthand and a --set of one key: the shorthand would hide the --set's value (here a
  // mistake, which then rendered).
  for (const char* both : {"--spp 1 --set render.spp=two", "--res 8x8 --set 'render.height = 4'",
                           "--set render.seed=3 --seed 3"}) {
    set = run(std::string("render box.obj -o both.exr ") + both, dir.path());
    EXPECT_EQ(set.code, 1) << both << "\n" << set.output;
    EXPECT_NE(set.output.find("both set render."), std::string::npos) << set.output;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "both.exr"));
}

TEST(Cli, BareObjRendersWithDefaultsAndWarnings) {
  TempDir dir;
  dir.write("box.obj", kBox);  // its box.mtl is missing: a warning, not an error
  CommandResult r =
      run("render box.obj -o out.exr --spp 2 --res 32x24 --preview out.png", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("box.mtl"), std::string::npos) << "missing MTL is reported";
  EXPECT_NE(r.output.find("default studio"), std::string::npos) << r.output;
  ImageRGBA img;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
  EXPECT_EQ(img.width, 32);
  EXPECT_EQ(img.height, 24);
  EXPECT_EQ(meta["illum/spp"], "2");
  EXPECT_EQ(meta["illum/policy"], "physical");
  EXPECT_NE(meta["illum/commandLine"].find("--spp 2"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.path() / "out.png"));
  // The box is in view: some pixels are covered.
  EXPECT_GT(img.at(16, 12)[3], 0.5f);
  // Without -o the output is <obj name>.exr in the current directory.
  ASSERT_EQ(run("render box.obj --spp 1 --res 8x8 --quiet", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "box.exr"));
}

TEST(Cli, SceneOutputAndPreviewFollowMinusO) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("box.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
  dir.write("s/scene.toml",
            "obj = \"../box.obj\"\n[render]\nwidth = 8\nheight = 8\nspp = 1\n"
            "[output]\nfile = \"frame.exr\"\npreview = \"frame.png\"\n");
  // Without -o: the scene's own outputs, relative to the scene file.
  ASSERT_EQ(run("render s/scene.toml -q", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "s/frame.exr"));
  EXPECT_TRUE(fs::exists(dir.path() / "s/frame.png"));
  // With -o: the EXR goes there and the preview next to it, named after it.
  ASSERT_EQ(run("render s/scene.toml -o out/x.exr -q", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "out/x.exr"));
  EXPECT_TRUE(fs::exists(dir.path() / "out/x.png"));
}

TEST(Cli, StrictTurnsWarningsIntoExitTwo) {
  TempDir dir;
  dir.write("box.obj", kBox);
  CommandResult r = run("render box.obj -o s.exr --spp 1 --res 8x8 --strict", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
}

TEST(Cli, UnreadableInputExitsWithTwo) {
  TempDir dir;
  CommandResult r = run("render missing.obj -o x.exr", dir.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.obj"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "x.exr"));
  dir.write("bad.toml", "obj = \"box.obj\"\n[render]\nspp = 4\nfrobnicate = 1\n");
  CommandResult bad = run("render bad.toml", dir.path());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("bad.toml:4"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("frobnicate"), std::string::npos) << bad.output;
  dir.write("syntax.toml", "obj = \"box.obj\"\n[render\n");
  EXPECT_EQ(run("render syntax.toml", dir.path()).code, 2);
}

// Regression (reliability issue, defect 1): vertices between 1e18 and FLT_MAX, or a camera at
// 1e30, made Embree abort inside rtcIntersect1. They are load errors now, naming the culprit.
TEST(Cli, CoordinatesOutsideTheSupportedRangeAreLoadErrors) {
  TempDir dir;
  for (const char* big : {"1e18", "1e13", "3.4e38"}) {
    // The culprit is named by the line of its `v` statement (after a comment line, so that the
    // line and the vertex number differ), and `illum info` refuses the scene the same way: it
    // printed a studio key light of intensity NaN and exited 0.
    dir.write("far.obj",
              std::string("v 0 0 0\n# far\nv ") + big + " 0 0\nv 0 " + big + " 0\nf 1 2 3\n");
    for (const char* command :
         {"render far.obj -o far.exr --res 8x8 --spp 1", "info far.obj", "info far.obj --json"}) {
      CommandResult r = run(command, dir.path());
      EXPECT_EQ(r.code, 2) << command << " " << big << ": " << r.output;
      EXPECT_NE(r.output.find("far.obj:3: vertex 2 at ("), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("nan"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(dir.path() / "far.exr"));
  }
  // In a called file, the called file's line.
  dir.write("part.obj", "v 1 1 1\nv 0 0 5e12\n");
  dir.write("caller.obj", "v 0 0 0\ncall part.obj\nv 0 1 0\nf 1 2 4\n");
  CommandResult called = run("info caller.obj", dir.path());
  EXPECT_EQ(called.code, 2) << called.output;
  EXPECT_NE(called.output.find("part.obj:2: vertex 3 at (0, 0, 5e+12)"), std::string::npos)
      << called.output;
  dir.write("box.obj", kBox);
  CommandResult cam = run(
      "render box.obj -o cam.exr --res 8x8 --spp 1 --set 'camera.from=[1e30,0.0,0.0]'", dir.path());
  EXPECT_EQ(cam.code, 2) << cam.output;
  EXPECT_NE(cam.output.find("camera position"), std::string::npos) << cam.output;
  CommandResult camInfo = run("info box.obj --set 'camera.from=[1e30,0.0,0.0]'", dir.path());
  EXPECT_EQ(camInfo.code, 2) << camInfo.output;
  EXPECT_NE(camInfo.output.find("camera position"), std::string::npos) << camInfo.output;
  CommandResult light =
      run("render box.obj -o l.exr --res 8x8 --spp 1 --set 'light=[{type=\"point\",position=[0.0,"
          "1e20,0.0]}]'",
          dir.path());
  EXPECT_EQ(light.code, 2) << light.output;
  EXPECT_NE(light.output.find("light 0"), std::string::npos) << light.output;
}

// Large scenes inside the range render with finite pixels and the model in view.
TEST(Cli, LargeCoordinatesInsideTheRangeRender) {
  TempDir dir;
  dir.write("big.obj", "v -1e11 -1e11 5e11\nv 1e11 -1e11 5e11\nv 0 1e11 5e11\nf 1 2 3\n");
  CommandResult r = run("render big.obj -o big.exr --res 16x16 --spp 2", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  ImageRGBA img;
  ASSERT_EQ(readExr(dir.path() / "big.exr", img), "");
  bool covered = false;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(img.at(x, y)[c]));
      covered |= img.at(x, y)[3] > 0.5f;
    }
  EXPECT_TRUE(covered);
}

TEST(Cli, UnwritableOutputExitsWithFour) {
  TempDir dir;
  dir.write("box.obj", kBox);
  CommandResult r =
      run("render box.obj -o /proc/illum-cannot-write.exr --spp 1 --res 8x8 --quiet", dir.path());
  EXPECT_EQ(r.code, 4) << r.output;
}

// Regression (reliability issue, defect 8): an unwritable output was found only after the
// render. Now it is refused before loading: no render banner, no progress.
TEST(Cli, UnwritableOutputsAreRefusedBeforeRendering) {
  TempDir dir;
  dir.write("box.obj", kBox);
  for (const char* args : {"-o /proc/illum-cannot-write.exr", "-o box.obj/out.exr",
                           "-o out.exr --preview /proc/illum-cannot-write.png",
                           "-o out.exr --preview box.obj/sub/p.png", "-o ."}) {
    CommandResult r = run(
        std::string("render box.obj ") + args + " --spp 1 --res 8x8 --progress lines", dir.path());
    EXPECT_EQ(r.code, 4) << args << ": " << r.output;
    EXPECT_NE(r.output.find("cannot write"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("triangles"), std::string::npos) << "rendered first: " << r.output;
    EXPECT_EQ(r.output.find("render:"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out.exr"));
}

// Regression (defect 8): --preview equal to -o silently replaced the EXR with a PNG.
TEST(Cli, PreviewOverTheExrIsRefused) {
  TempDir dir;
  dir.write("box.obj", kBox);
  ASSERT_EQ(run("render box.obj -o out.exr --spp 1 --res 8x8 --quiet", dir.path()).code, 0);
  const auto before = fs::last_write_time(dir.path() / "out.exr");
  for (const char* preview : {"out.exr", "./out.exr", "../"}) {
    std::string p = preview;
    if (p == "../") p = "../" + dir.path().filename().string() + "/out.exr";
    CommandResult r =
        run("render box.obj -o out.exr --preview " + p + " --spp 1 --res 8x8", dir.path());
    EXPECT_EQ(r.code, 4) << p << ": " << r.output;
    EXPECT_NE(r.output.find("is the same file as -o out.exr"), std::string::npos) << r.output;
  }
  EXPECT_EQ(before, fs::last_write_time(dir.path() / "out.exr"));
  ImageRGBA img;
  EXPECT_EQ(readExr(dir.path() / "out.exr", img), "") << "the EXR is still an EXR";
}

// Output names are checked before the render: a preview that is no display image, an empty
// -o, a scene file's empty path; each message names the flag or key that gave the name.
TEST(Cli, OutputNamesAreCheckedBeforeRendering) {
  TempDir dir;
  dir.write("box.obj", kBox);
  for (const char* args : {"-o out.exr --preview x.obj", "-o out.exr --preview x.hdr",
                           "-o out.exr --preview noext", "-o ''"}) {
    CommandResult r = run(std::string("render box.obj --spp 1 --res 8x8 ") + args, dir.path());
    EXPECT_EQ(r.code, 1) << args << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out.exr")) << "refused before rendering";
  CommandResult r = run("render box.obj --spp 1 --res 8x8 -o out.exr --preview x.obj", dir.path());
  EXPECT_NE(r.output.find("--preview x.obj: a preview is a display-referred"), std::string::npos)
      << r.output;
  dir.write("hdr.toml", "obj = \"box.obj\"\n[output]\nfile = \"x.hdr\"\n");
  r = run("render hdr.toml --spp 1 --res 8x8", dir.path());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("'x.hdr': output.file takes .exr"), std::string::npos) << r.output;
  dir.write("same.toml", "obj = \"box.obj\"\n[output]\nfile = \"x.exr\"\npreview = \"x.exr\"\n");
  r = run("render same.toml --spp 1 --res 8x8", dir.path());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("output.preview x.exr is the same file as output.file x.exr"),
            std::string::npos)
      << r.output;
  dir.write("empty.toml", "obj = \"\"\n");
  r = run("render empty.toml --spp 1 --res 8x8", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("empty.toml:1: 'obj' is empty"), std::string::npos) << r.output;
  // A file named ".exr" is an EXR.
  EXPECT_EQ(run("render box.obj --spp 1 --res 8x8 -q -o .exr", dir.path()).code, 0);
}

// Regression (defect 8): --res 99999999999x2 overflowed to 1215752191.
TEST(Cli, ResolutionOverflowIsAUsageError) {
  TempDir dir;
  dir.write("box.obj", kBox);
  for (const char* res :
       {"99999999999x2", "2x99999999999", "32769x2", "0x8", "-8x8", "8x", "x8", "8x8x8", "8 x8"}) {
    CommandResult r = run(std::string("render box.obj -o o.exr --res '") + res + "'", dir.path());
    EXPECT_EQ(r.code, 1) << res << ": " << r.output;
    EXPECT_NE(r.output.find("1-32768"), std::string::npos) << r.output;
  }
  EXPECT_EQ(run("render box.obj -o o.exr --res 7X5 --spp 1 --quiet", dir.path()).code, 0);
}

// Regression (defect 7): when the reader of stderr goes away the render goes on and finishes.
TEST(Cli, ClosedStderrPipeDoesNotKillTheRender) {
  TempDir dir;
  dir.write("box.obj", kBox);
  const std::string cmd = "cd '" + dir.path().string() + "' && bash -c \"'" +
                          std::string(ILLUM_BINARY) +
                          "' render box.obj -o out.exr --spp 64 --res 64x64 --progress lines 2>&1 "
                          "| head -c 1 >/dev/null; exit \\${PIPESTATUS[0]}\"";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  ImageRGBA img;
  EXPECT_EQ(readExr(dir.path() / "out.exr", img), "");
}

TEST(Cli, BadObjLinesAreReportedWithFileAndLine) {
  TempDir dir;
  dir.write("b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nv 1 nonsense 2\n");
  CommandResult r = run("info b.obj", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("b.obj:5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("b.obj:6"), std::string::npos) << r.output;
  EXPECT_EQ(run("info b.obj --strict", dir.path()).code, 2);
}

TEST(Cli, InfoSaysWhatEachMaterialBecame) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("box.mtl", "newmtl red\nKd 0.8 0.1 0.1\nKs 0.2 0.2 0.2\nNs 100\nillum 2\n");
  CommandResult r = run("info box.obj", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("red"), std::string::npos);
  EXPECT_NE(r.output.find("GGX"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Lambert"), std::string::npos);
  EXPECT_NE(r.output.find("12 triangles"), std::string::npos) << r.output;
}

// MTL values out of range warn where they are written and render as README says (`illum -0.4`
// became a silent unlit illum 0); info shows illum as written, not as the double nearest its
// float (`illum 2.9000000953674316`).
// info tells what that render will do: the outputs render refuses, info refuses alike (the
// same message and exit code), and an ordinary plan still reports.
TEST(Cli, InfoRefusesTheOutputsRenderRefuses) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("out.toml", "obj = \"box.obj\"\n[output]\nfile = \"../elsewhere/out.exr\"\n");
  const struct {
    const char* args;
    int code;
    const char* says;
  } cases[] = {
      {"box.obj -o x.hdr", 1, "-o takes .exr"},
      {"box.obj -o x.exr --preview x.exr", 4, "is the same file as -o x.exr"},
      {"box.obj -o x.exr --preview x.obj", 1, "a preview is a display-referred"},
      {"out.toml", 4, "[output] file is ../elsewhere/out.exr, outside the scene"},
  };
  for (const auto& c : cases) {
    const CommandResult info = run(std::string("info ") + c.args, dir.path());
    const CommandResult render =
        run(std::string("render ") + c.args + " --res 8x8 --spp 1", dir.path());
    EXPECT_EQ(info.code, c.code) << c.args << "\n" << info.output;
    EXPECT_EQ(render.code, c.code) << c.args << "\n" << render.output;
    EXPECT_NE(info.output.find(c.says), std::string::npos) << c.args << "\n" << info.output;
  }
  EXPECT_EQ(run("info box.obj -o x.exr --preview x.png", dir.path()).code, 0);
}

// An output never replaces an input: a preview named as the texture, the EXR as the
// environment map, either as the scene file or the MTL (usage errors, nothing written).
TEST(Cli, OutputsNeverReplaceTheScenesInputs) {
  TempDir dir;
  dir.write("box.obj", kBox);
  // A texture the MTL uses: the render's own preview of the box, as a PNG.
  ASSERT_EQ(
      run("render box.obj -o first.exr --preview tex.png --res 8x8 --spp 1 -q", dir.path()).code,
      0);
  dir.write("box.mtl", "newmtl red\nKd 0.8 0.1 0.1\nmap_Kd tex.png\n");
  ASSERT_EQ(
      run("render box.obj -o first.exr --preview env.png --res 8x8 --spp 1 -q", dir.path()).code,
      0);
  ASSERT_EQ(run("render box.obj -o env.exr --res 8x8 --spp 1 -q", dir.path()).code, 0);
  dir.write("s.toml", "obj = \"box.obj\"\n[environment]\nmap = \"env.exr\"\n");
  const auto texture = fs::last_write_time(dir.path() / "tex.png");
  const auto environment = fs::last_write_time(dir.path() / "env.exr");
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"render box.obj -o out.exr --preview ./tex.png", "--preview ./tex.png is a texture of"},
      {"render s.toml -o env.exr", "-o env.exr is the environment map"},
      {"render box.obj -o tex.png", "-o tex.png is a texture of material 'red'"},
      {"lookdev box.mtl -o sheet.exr --preview tex.png", "--preview tex.png is a texture of"},
      {"lookdev box.mtl -o env.exr --env env.exr", "-o env.exr is the environment map"},
      {"lookdev box.mtl -o sheet.exr --preview tex.png --watch --max-updates 1",
       "--preview tex.png is a texture of"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(std::string(c.args) + " --res 8x8 --spp 1", dir.path());
    EXPECT_EQ(r.code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(texture, fs::last_write_time(dir.path() / "tex.png"));
  EXPECT_EQ(environment, fs::last_write_time(dir.path() / "env.exr"));
}

TEST(Cli, InfoWarnsAtOutOfRangeMtlValuesAndShowsThemAsWritten) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("box.mtl", "newmtl red\nKd .5 .5 .5\nKs .5 .5 .5\nillum -0.4\nd 2\n");
  CommandResult r = run("info box.obj", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("box.mtl:4:7: warning: illum -0.4 is outside 0-10: rendered as illum 2"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("box.mtl:5:3: warning: 'd' 2 is outside [0, 1]: 1 used"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("illum -0.4 -> Lambert"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GGX"), std::string::npos) << "illum 2, not unlit 0\n" << r.output;
  EXPECT_EQ(run("info box.obj --strict", dir.path()).code, 2);

  dir.write("box.mtl", "newmtl red\nKd .5 .5 .5\nKs .5 .5 .5\nillum 2.9\n");
  r = run("info box.obj", dir.path());
  EXPECT_NE(r.output.find("illum 2.9 -> "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("box.mtl:4:7: warning: illum 2.9 is not an integer: rounded to illum 3"),
            std::string::npos)
      << r.output;
  r = run("info box.obj --json", dir.path());
  EXPECT_NE(r.output.find("\"illum\": 2.9,"), std::string::npos) << r.output;
}

TEST(Cli, CompareFollowsIdiffExitCodes) {
  TempDir dir;
  dir.write("box.obj", kBox);
  ASSERT_EQ(run("render box.obj -o a.exr --spp 2 --res 16x16 --quiet", dir.path()).code, 0);
  ASSERT_EQ(run("render box.obj -o b.exr --spp 2 --res 16x16 --quiet", dir.path()).code, 0);
  ASSERT_EQ(run("render box.obj -o c.exr --spp 2 --res 16x16 --seed 9 --quiet", dir.path()).code,
            0);
  ASSERT_EQ(run("render box.obj -o d.exr --spp 2 --res 8x8 --quiet", dir.path()).code, 0);
  EXPECT_EQ(run("compare a.exr b.exr", dir.path()).code, 0);
  CommandResult diff = run("compare a.exr c.exr --fail 1e-6 --diff diff.exr", dir.path());
  EXPECT_EQ(diff.code, 2) << diff.output;
  EXPECT_TRUE(fs::exists(dir.path() / "diff.exr"));
  EXPECT_EQ(run("compare a.exr c.exr --fail 100 --warn 100", dir.path()).code, 0);
  EXPECT_EQ(run("compare a.exr d.exr", dir.path()).code, 3);
  EXPECT_EQ(run("compare a.exr nothere.exr", dir.path()).code, 4);
}

TEST(Cli, ThreadCountNeverChangesTheImage) {
  TempDir dir;
  dir.write("box.obj", kBox);
  ASSERT_EQ(run("render box.obj -o t1.exr --spp 4 --res 24x24 --threads 1 -q", dir.path()).code, 0);
  ASSERT_EQ(run("render box.obj -o t2.exr --spp 4 --res 24x24 --threads 2 -q", dir.path()).code, 0);
  EXPECT_EQ(run("compare t1.exr t2.exr --fail 0 --warn 0", dir.path()).code, 0);
}

// Start-up (issue #7): OpenImageIO and OpenColorIO (and the imaging module that links them) are
// loaded only for textures, non-EXR images, previews and the OCIO transforms. The dynamic
// loader's own record (LD_DEBUG=files: one "file=<library>" line for every object it loads, at
// start-up or by dlopen) tells what a command loaded, whatever our code believes it did.
struct Loaded {
  bool oiio = false, ocio = false, module = false, display = false;
};

Loaded loadedBy(const CommandResult& r) {
  Loaded l;
  l.oiio = r.output.find("file=libOpenImageIO") != std::string::npos;
  l.ocio = r.output.find("file=libOpenColorIO") != std::string::npos;
  l.module = r.output.find("libillum_imaging.so") != std::string::npos;
  l.display = r.output.find("libillum_display.so") != std::string::npos;
  return l;
}

CommandResult runTraced(const std::string& args, const fs::path& cwd) {
  return runWith("LD_DEBUG=files ILLUM_TEXTURE_CACHE='" + (cwd / "tx").string() + "'", args, cwd);
}

void writeSky(const fs::path& path) {
  ImageRGBA sky(8, 4);
  for (size_t i = 0; i < sky.pixels.size(); ++i) sky.pixels[i] = (i % 4 == 3) ? 1.0f : 0.5f;
  ASSERT_EQ(writeExr(path, sky, {}), "");
}

TEST(Cli, UntexturedExrWorkLoadsNeitherOpenImageIONorOpenColorIO) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("box.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
  writeSky(dir.path() / "sky.exr");
  dir.write("scene.toml",
            "obj = \"box.obj\"\n[render]\nwidth = 16\nheight = 16\nspp = 1\n"
            "[environment]\nmap = \"sky.exr\"\n");

  // The loader sees every library: make sure this check can see one at all.
  CommandResult help = runTraced("--help", dir.path());
  ASSERT_EQ(help.code, 0) << help.output;
  ASSERT_NE(help.output.find("file=libembree3"), std::string::npos) << help.output;
  Loaded l = loadedBy(help);
  EXPECT_FALSE(l.oiio || l.ocio || l.module || l.display) << help.output;

  CommandResult render = runTraced("render scene.toml -o out.exr -q", dir.path());
  ASSERT_EQ(render.code, 0) << render.output;
  l = loadedBy(render);
  EXPECT_FALSE(l.oiio) << render.output;
  EXPECT_FALSE(l.ocio) << render.output;
  EXPECT_FALSE(l.module || l.display) << render.output;
  // The metadata still names the OCIO config and its working space (read without OCIO).
  ImageRGBA img;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
  // Named by its name, not by a path inside the source tree.
  EXPECT_EQ(meta["illum/ocioConfig"], "illum-cg-config-v1");
  EXPECT_EQ(meta["illum/workingColorSpace"], "Linear Rec.709 (sRGB)");
  EXPECT_NE(meta["illum/environment"].find("sky.exr (8x4)"), std::string::npos)
      << meta["illum/environment"];

  for (const char* args : {"info scene.toml", "compare out.exr out.exr"}) {
    CommandResult r = runTraced(args, dir.path());
    EXPECT_EQ(r.code, 0) << args << "\n" << r.output;
    l = loadedBy(r);
    EXPECT_FALSE(l.oiio || l.ocio || l.module) << args << "\n" << r.output;
  }
}

// Issue #10's first look: a PNG preview (and a lookdev sheet's labels) needs OCIO, libpng and
// FreeType, which the display module links, and not OpenImageIO's module (0.25 s to load).
TEST(Cli, PngPreviewsAndLookdevLoadTheDisplayModuleNotOpenImageIO) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("lib.mtl", "newmtl red\nKd 0.7 0.1 0.1\nKs 0.2 0.2 0.2\nNs 50\nillum 2\n");
  // A render's PNG preview, and a lookdev sheet (PNG and labels).
  for (const auto& [args, png] :
       {std::pair{"render box.obj -o a.exr --preview a.png --res 16x16 --spp 1 -q", "a.png"},
        std::pair{"lookdev lib.mtl -o sheet.exr --res 48x48 --spp 1 -q", "sheet.png"}}) {
    CommandResult r = runTraced(args, dir.path());
    ASSERT_EQ(r.code, 0) << args << "\n" << r.output;
    const Loaded l = loadedBy(r);
    EXPECT_TRUE(l.display && l.ocio) << args << "\n" << r.output;
    EXPECT_FALSE(l.oiio || l.module) << args << "\n" << r.output;
    EXPECT_TRUE(fs::exists(dir.path() / png)) << args;
  }

  // Other preview formats still go through OpenImageIO.
  CommandResult jpeg =
      runTraced("render box.obj -o b.exr --preview b.jpg --res 16x16 --spp 1 -q", dir.path());
  ASSERT_EQ(jpeg.code, 0) << jpeg.output;
  EXPECT_TRUE(loadedBy(jpeg).module && loadedBy(jpeg).oiio) << jpeg.output;
}

TEST(Cli, OcioConfigIsNamedAsOpenColorIOWouldName) {
  TempDir dir;
  dir.write("box.obj", kBox);
  std::ifstream in(std::string(ILLUM_SOURCE_DIR) + "/config/ocio/config.ocio");
  std::stringstream text;
  text << in.rdbuf();
  const std::string config = text.str();
  dir.write("plain.ocio", config);
  // scene_linear named by an alias: only OCIO knows the canonical name, so it is asked.
  std::string aliased = config;
  const std::string role = "scene_linear: Linear Rec.709 (sRGB)";
  ASSERT_NE(aliased.find(role), std::string::npos);
  aliased.replace(aliased.find(role), role.size(), "scene_linear: lin_rec709");
  dir.write("aliased.ocio", aliased);

  for (const char* name : {"plain.ocio", "aliased.ocio"}) {
    const fs::path path = dir.path() / name;
    CommandResult r = runWith("LD_DEBUG=files OCIO='" + path.string() + "'",
                              "render box.obj -o out.exr --res 8x8 --spp 1 -q", dir.path());
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(loadedBy(r).ocio, std::string(name) == "aliased.ocio") << name;
    ImageRGBA img;
    std::map<std::string, std::string> meta;
    ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
    EXPECT_EQ(meta["illum/ocioConfig"], "$OCIO=" + path.string() + " (illum-cg-config-v1)");
    EXPECT_EQ(meta["illum/workingColorSpace"], "Linear Rec.709 (sRGB)") << name;
  }
  // A missing $OCIO config is refused before the render, naming it (exit 1, as a bad
  // environment is the caller's mistake; first-contact issue).
  CommandResult missing = runWith("OCIO=/nonexistent/config.ocio",
                                  "render box.obj -o out.exr --res 8x8 --spp 1 -q", dir.path());
  EXPECT_EQ(missing.code, 1) << missing.output;
  EXPECT_NE(missing.output.find("/nonexistent/config.ocio"), std::string::npos) << missing.output;
}

TEST(Cli, TexturesPreviewsAndOtherImagesLoadTheImagingModule) {
  TempDir dir;
  dir.write("quad.obj",
            "mtllib quad.mtl\nusemtl checker\n"
            "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "f 1/1 2/2 3/3 4/4\n");
  dir.write("quad.mtl", "newmtl checker\nKd 1 1 1\nmap_Kd checker.ppm\n");
  // A 2x2 red/blue checker as plain PPM: readable by OIIO, written without it.
  dir.write("checker.ppm", "P3\n2 2\n255\n255 0 0  0 0 255\n0 0 255  255 0 0\n");
  dir.write("scene.toml",
            "obj = \"quad.obj\"\n[camera]\nfrom = [0.0, 0.0, 3.0]\nto = [0.0, 0.0, 0.0]\n"
            "fov = 40.0\n[render]\nwidth = 16\nheight = 16\nspp = 4\n"
            "[environment]\ncolor = [1.0, 1.0, 1.0]\n");

  CommandResult textured = runTraced("render scene.toml -o tex.exr -q", dir.path());
  ASSERT_EQ(textured.code, 0) << textured.output;
  Loaded l = loadedBy(textured);
  EXPECT_TRUE(l.module && l.oiio) << textured.output;
  ImageRGBA img;
  ASSERT_EQ(readExr(dir.path() / "tex.exr", img), "");
  // The map is applied: the centre of the quad sees both red and blue texels, never green.
  const float* c = img.at(8, 8);
  EXPECT_GT(c[0] + c[2], 0.05f);
  EXPECT_LT(c[1], 0.01f);

  CommandResult preview = runTraced("render scene.toml -o p.exr --preview p.png -q", dir.path());
  ASSERT_EQ(preview.code, 0) << preview.output;
  l = loadedBy(preview);
  EXPECT_TRUE(l.module && l.oiio && l.ocio) << preview.output;
  EXPECT_TRUE(fs::exists(dir.path() / "p.png"));

  // compare reads other formats through the module.
  CommandResult compare = runTraced("compare p.png p.png", dir.path());
  EXPECT_EQ(compare.code, 0) << compare.output;
  EXPECT_TRUE(loadedBy(compare).oiio) << compare.output;
  // The preview has no alpha, the EXR has: not comparable until --channels picks the colour.
  EXPECT_EQ(run("compare p.png p.exr", dir.path()).code, 3);
  EXPECT_EQ(run("compare p.png p.exr --channels R,G,B", dir.path()).code, 2);
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// Every `build/bin/illum ...` command that README.md shows works exactly as written, from the
// repository root (outputs go to out/, which git ignores).
// The SIMD kernels run as AVX-512 or AVX2 where the CPU has it and as baseline SSE2 code
// elsewhere; all must give the same bits (lane-wise IEEE operations, no FMA contraction).
// ILLUM_SIMD=baseline and ILLUM_SIMD=avx2 force those clones on this machine (on a CPU without
// AVX-512, avx2 is the native one and without AVX2 both are the baseline). Scenes: the Cornell box
// (emissive triangles), a bare OBJ under the default white sky, and a lookdev sheet (a glossy and a
// matte material under the studio map, on the shadow-matte ground: the map's lane-parallel sampling
// and lookups, lights/environment_lanes.h, in the kernel and in the general path).
TEST(Cli, SimdKernelGivesTheSameBitsOnEveryIsa) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("lib.mtl",
            "newmtl red\nKd 0.7 0.1 0.1\nKs 0.3 0.3 0.3\nNs 200\nillum 2\n"
            "newmtl grey\nKd 0.5 0.5 0.5\nillum 1\n");
  const std::string cornell =
      std::string(ILLUM_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.toml";
  for (const std::string& command : {"render '" + cornell + "'", std::string("render box.obj"),
                                     std::string("lookdev lib.mtl --no-labels")}) {
    const std::string args = command + " --res 48x40 --spp 8 --seed 3 -q -o ";
    ASSERT_EQ(run(args + "native.exr", dir.path()).code, 0);
    ImageRGBA a;
    ASSERT_EQ(readExr(dir.path() / "native.exr", a), "");
    for (const std::string isa : {"baseline", "avx2"}) {
      const std::string cmd = "cd '" + dir.path().string() + "' && ILLUM_SIMD=" + isa + " '" +
                              std::string(ILLUM_BINARY) + "' " + args + isa + ".exr";
      ASSERT_EQ(std::system(cmd.c_str()), 0);
      ImageRGBA b;
      ASSERT_EQ(readExr(dir.path() / (isa + ".exr"), b), "");
      ASSERT_EQ(a.pixels.size(), b.pixels.size());
      EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)))
          << command << ", ILLUM_SIMD=" << isa;
    }
  }
}

// The default studio's ground lies a hair below the model, not in the plane of its lowest
// faces: a flat white illum 0 quad seen from above is exactly 1 (the quad and the ground were
// hit at random, 0.32-0.84), and so is one lying under a taller model.
TEST(Cli, TheStudioGroundDoesNotFightTheModelsLowestFaces) {
  TempDir dir;
  dir.write("w.mtl", "newmtl white\nKd 1 1 1\nillum 0\n");
  const std::string quad =
      "mtllib w.mtl\nusemtl white\nv -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3 4\n";
  dir.write("flat.obj", quad);
  dir.write("tall.obj", quad + "v 1.5 1.5 0\nv 1.9 1.5 0\nv 1.7 1.7 3\nf 5 6 7\n");
  for (const char* model : {"flat.obj", "tall.obj"}) {
    const CommandResult r = run(
        std::string("render ") + model + " -o top.exr --res 64x64 --spp 16 --view top --up z -q",
        dir.path());
    ASSERT_EQ(r.code, 0) << r.output;
    ImageRGBA img;
    ASSERT_EQ(readExr(dir.path() / "top.exr", img), "");
    int off = 0;
    for (int y = 28; y < 36; ++y)
      for (int x = 28; x < 36; ++x)
        for (int c = 0; c < 3; ++c) off += img.at(x, y)[c] != 1.0f;
    EXPECT_EQ(off, 0) << model << ": pixel values other than 1 in the quad's centre";
  }
}

// Regression (reliability issue, defect 8): a FIFO given as a file blocked the load forever.
// Non-regular files are refused: an MTL one is not found (a warning; the render goes on), a
// scene file or OBJ one is a load error.
TEST(Cli, FifosAreRefusedNotWaitedOn) {
  TempDir dir;
  dir.write("box.obj", kBox);  // mtllib box.mtl
  ASSERT_EQ(::mkfifo((dir.path() / "box.mtl").c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo((dir.path() / "scene.toml").c_str(), 0600), 0);
  CommandResult r = run("render box.obj -o out.exr --spp 1 --res 8x8 --progress none", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("'box.mtl' not found"), std::string::npos) << r.output;
  CommandResult s = run("render scene.toml -o s.exr --spp 1 --res 8x8", dir.path());
  EXPECT_EQ(s.code, 2) << s.output;
  ASSERT_EQ(::mkfifo((dir.path() / "pipe.obj").c_str(), 0600), 0);
  for (const char* command : {"render pipe.obj -o p.exr --spp 1 --res 8x8", "info pipe.obj"}) {
    CommandResult o = run(command, dir.path());
    EXPECT_EQ(o.code, 2) << command << ": " << o.output;
    EXPECT_NE(o.output.find("not a regular file"), std::string::npos) << o.output;
  }
  // A scene's environment map that is a FIFO: refused with a warning, and the render goes on
  // (the scene hash opened it anyway and blocked). A lookdev library that is a FIFO, a device
  // or a folder: a load error (it blocked, read /dev/zero until memory ran out, or said the
  // folder defined no material).
  ASSERT_EQ(::mkfifo((dir.path() / "sky.exr").c_str(), 0600), 0);
  dir.write("sky.toml", "obj = \"box.obj\"\n[environment]\nmap = \"sky.exr\"\n");
  r = runWith("timeout 60", "render sky.toml -o sky-out.exr --spp 1 --res 8x8 --progress none",
              dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("cannot read sky.exr: not a regular file"), std::string::npos)
      << r.output;
  ASSERT_EQ(::mkfifo((dir.path() / "lib.mtl").c_str(), 0600), 0);
  fs::create_directories(dir.path() / "folder.mtl");
  for (const char* library : {"lib.mtl", "/dev/zero", "folder.mtl"}) {
    r = runWith("timeout 60", std::string("lookdev ") + library + " -o l.exr -q", dir.path());
    EXPECT_EQ(r.code, 2) << library << ": " << r.output;
    EXPECT_NE(r.output.find("not a regular file"), std::string::npos) << library << r.output;
  }
}

// Regression (reliability issue, defect 6): SIGTERM, SIGINT or SIGHUP while the EXR is being
// written left the hidden temporary file behind. The test waits for the temporary to appear,
// signals the render and checks that nothing but the inputs is left.
TEST(Cli, TerminationSignalsDuringTheWriteLeaveNoTemporaries) {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    TempDir dir;
    dir.write("box.obj", kBox);
    const pid_t pid =
        spawnIllum(dir.path(), "render", "box.obj", "-o", "out.exr", "--res", "2500x2500", "--spp",
                   "1", "--max-depth", "1", "--progress", "none");
    ASSERT_GE(pid, 0);
    auto temporaries = [&] {
      int n = 0;
      for (const auto& e : fs::directory_iterator(dir.path()))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
      return n;
    };
    bool seen = false;
    for (int i = 0; i < 60000 && !seen; ++i) {  // up to a minute, in steps of 1 ms
      seen = temporaries() > 0;
      if (!seen) ::usleep(1000);
      int status = 0;
      if (!seen && ::waitpid(pid, &status, WNOHANG) == pid) break;  // finished first
    }
    if (seen) ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(seen) << "the render ended before its temporary file was seen";
    if (seen) {
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << sig;
      EXPECT_EQ(temporaries(), 0) << "signal " << sig;
      EXPECT_FALSE(fs::exists(dir.path() / "out.exr"));
    }
  }
}

// Regression (reliability issue #11, defect 6): SIGTERM during a texture conversion left the
// .tx being written in the cache. The imaging module's guard registers it in the executable's
// registry (core/temp_files.h), whose handler removes it. A 3000x3000 map takes long enough to
// convert that the test sees the temporary, signals, and checks that the cache holds nothing.
TEST(Cli, TerminationDuringATextureConversionLeavesNoTemporary) {
  TempDir dir;
  const fs::path cache = dir.path() / "cache";
  {
    const int w = 3000, h = 3000;
    std::ofstream ppm(dir.path() / "big.ppm", std::ios::binary);
    ppm << "P6\n" << w << " " << h << "\n255\n";
    std::string row(size_t(w) * 3, '\0');
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        row[size_t(x) * 3] = char(x * 255 / w);
        row[size_t(x) * 3 + 1] = char(y * 255 / h);
        row[size_t(x) * 3 + 2] = char((x ^ y) & 0xff);
      }
      ppm.write(row.data(), std::streamsize(row.size()));
    }
  }
  dir.write("t.mtl", "newmtl t\nKd 1 1 1\nmap_Kd big.ppm\n");
  dir.write("t.obj",
            "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl t\n"
            "f 1/1 2/2 3/3\n");
  auto temporaries = [&] {
    int n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(cache, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().filename().string().find(".tmp") != std::string::npos) ++n;
    return n;
  };
  ::setenv("ILLUM_TEXTURE_CACHE", cache.c_str(), 1);
  const pid_t pid = spawnIllum(dir.path(), "render", "t.obj", "-o", "out.exr", "--res", "8x8",
                               "--spp", "1", "--progress", "none");
  ::unsetenv("ILLUM_TEXTURE_CACHE");
  ASSERT_GE(pid, 0);
  bool seen = false;
  for (int i = 0; i < 120000 && !seen; ++i) {  // up to two minutes, in steps of 1 ms
    seen = temporaries() > 0;
    if (!seen) ::usleep(1000);
    int status = 0;
    if (!seen && ::waitpid(pid, &status, WNOHANG) == pid) break;  // finished first
  }
  if (seen) ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(seen) << "the render ended before its temporary .tx was seen";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_EQ(temporaries(), 0);
  EXPECT_FALSE(fs::exists(dir.path() / "out.exr"));
}

// Regression (reliability issue, defect 2): on a full disk the EXR fitted, the PNG did not, and
// the render said "wrote" and exited 0. The preview is now read back before it is published:
// exit 4, the EXR intact, no temporary left. Needs root for a small tmpfs; skipped otherwise.
TEST(Cli, PreviewOnAFullDiskIsAWriteError) {
  if (::getuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  TempDir dir;
  dir.write("box.obj", kBox);
  const std::string args = "render box.obj --res 48x48 --spp 4 -q -o ";
  ASSERT_EQ(run(args + "probe.exr", dir.path()).code, 0);
  const auto exrSize = fs::file_size(dir.path() / "probe.exr");
  const fs::path disk = dir.path() / "disk";
  fs::create_directories(disk);
  // Room for the EXR (and its temporary, renamed in place) but not for the PNG as well.
  const size_t pages = (exrSize + 4095) / 4096;
  const std::string mount = "mount -t tmpfs -o size=" + std::to_string(pages * 4096) +
                            " illum-test '" + disk.string() + "' 2>/dev/null";
  if (std::system(mount.c_str()) != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  CommandResult r = run(args + "disk/out.exr --preview disk/out.png", dir.path());
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(disk)) left.push_back(e.path().filename().string());
  ImageRGBA img;
  const std::string exrError = readExr(disk / "out.exr", img);
  std::system(("umount '" + disk.string() + "'").c_str());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("preview"), std::string::npos) << r.output;
  EXPECT_EQ(exrError, "") << "the EXR was written completely";
  EXPECT_EQ(left, std::vector<std::string>{"out.exr"}) << "no PNG and no temporary";
}

// Regression (reliability issue, defect 5): a scene file's [output] could overwrite any file the
// user can write. Outputs it names must resolve (symlinks followed) inside its folder or the
// current directory; -o/--preview or --allow-outside are the user's own word.
TEST(Cli, SceneFileOutputsStayInsideTheirFolders) {
  TempDir dir, elsewhere;
  dir.write("box.obj", kBox);
  fs::create_directories(dir.path() / "s");
  fs::create_symlink(elsewhere.path(), dir.path() / "s" / "link");
  auto scene = [&](const std::string& file, const std::string& preview) {
    dir.write("s/scene.toml",
              "obj = \"../box.obj\"\n[render]\nwidth = 8\nheight = 8\nspp = 1\n"
              "[output]\nfile = \"" +
                  file + "\"\n" + (preview.empty() ? "" : "preview = \"" + preview + "\"\n"));
  };
  const std::string outside = (elsewhere.path() / "victim.exr").string();
  for (const std::string& file :
       {outside, std::string("link/victim.exr"), std::string("../../victim.exr")}) {
    scene(file, "");
    CommandResult r = run("render s/scene.toml", dir.path());
    EXPECT_EQ(r.code, 4) << file << ": " << r.output;
    EXPECT_NE(r.output.find("outside the scene's folder"), std::string::npos) << r.output;
  }
  scene("ok.exr", outside + ".png");
  EXPECT_EQ(run("render s/scene.toml", dir.path()).code, 4) << "a preview outside";
  EXPECT_FALSE(fs::exists(elsewhere.path() / "victim.exr"));
  EXPECT_FALSE(fs::exists(outside + ".png"));
  // Inside the scene's folder or the current directory: fine.
  scene("frame.exr", "frame.png");
  EXPECT_EQ(run("render s/scene.toml -q", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(dir.path() / "s" / "frame.exr"));
  // The user's own -o, or --allow-outside, may write anywhere.
  scene(outside, "");
  EXPECT_EQ(run("render s/scene.toml -q -o mine.exr", dir.path()).code, 0);
  EXPECT_EQ(run("render s/scene.toml -q --allow-outside", dir.path()).code, 0);
  EXPECT_TRUE(fs::exists(elsewhere.path() / "victim.exr"));
}

// Regression (reliability issue, defect 5): mtllib and map paths could read any file (lines of
// /etc/passwd were echoed in warnings). Reads stay inside the scene file's folder, the OBJ's,
// the current directory and --search-path directories, symlinks resolved.
TEST(Cli, ScenesReadOnlyInsideTheirFolders) {
  TempDir dir, elsewhere;
  elsewhere.write("secret.mtl", "newmtl red\nKd 1 0 0\nmap_Kd secret.png\n");
  elsewhere.write("secret.obj", kBox);
  dir.write("a/box.obj", std::string("mtllib /etc/passwd\nmtllib ") +
                             (elsewhere.path() / "secret.mtl").string() +
                             "\nmtllib link/secret.mtl\n" + kBox);
  fs::create_symlink(elsewhere.path(), dir.path() / "a" / "link");
  CommandResult r = run("info a/box.obj", dir.path());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("root:"), std::string::npos) << "no line of /etc/passwd: " << r.output;
  EXPECT_NE(r.output.find("outside the folders this scene may read"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("Kd 1 0 0"), std::string::npos);
  // --allow-outside reads them (and then the red material is found).
  CommandResult allowed = run("info a/box.obj --allow-outside", dir.path());
  EXPECT_EQ(allowed.code, 0) << allowed.output;
  EXPECT_EQ(allowed.output.find("outside the folders"), std::string::npos) << allowed.output;
  // A scene file's obj outside its folder and the current directory is a load error.
  dir.write("s/scene.toml", "obj = \"" + (elsewhere.path() / "secret.obj").string() + "\"\n");
  for (const char* command : {"info s/scene.toml", "render s/scene.toml -o o.exr --spp 1"}) {
    CommandResult s = run(command, dir.path());
    EXPECT_EQ(s.code, 2) << command << ": " << s.output;
    EXPECT_NE(s.output.find("lies outside"), std::string::npos) << s.output;
  }
  EXPECT_EQ(
      run("render s/scene.toml -o o.exr --spp 1 --res 8x8 -q --allow-outside", dir.path()).code, 0);
}

// README, Security: `call` reads only inside the scene's folders too (symlinks resolved), and a
// called file that is not OBJ (here /etc/passwd, through --allow-outside) is never quoted.
TEST(Cli, CalledFilesOnlyInsideTheirFoldersAndNeverQuoted) {
  TempDir dir;
  dir.write("outside.obj", "v 5 5 5\n");
  dir.write("scene/u.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\ncall pw.obj\ncall ../outside.obj\n");
  fs::create_symlink("/etc/passwd", dir.path() / "scene" / "pw.obj");
  CommandResult r = run("info u.obj", dir.path() / "scene");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("root:"), std::string::npos) << "no line of /etc/passwd: " << r.output;
  EXPECT_NE(r.output.find("u.obj:5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("u.obj:6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("outside the folders this scene may read"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("vertices  3 v,"), std::string::npos) << r.output;
  CommandResult allowed = run("info u.obj --allow-outside", dir.path() / "scene");
  EXPECT_EQ(allowed.code, 0) << allowed.output;
  EXPECT_EQ(allowed.output.find("root:"), std::string::npos) << allowed.output;
  EXPECT_NE(allowed.output.find("not an OBJ file"), std::string::npos) << allowed.output;
}

// Regression (reliability issue, defect 8): concurrent renders to one path could leave an EXR
// and a PNG from different runs. The write phase holds an advisory lock on the output's
// directory: while another process holds it, the render writes nothing; once released, it
// writes its pair.
TEST(Cli, OutputsAreWrittenUnderADirectoryLock) {
  TempDir dir;
  dir.write("box.obj", kBox);
  fs::create_directories(dir.path() / "out");
  const int held = ::open((dir.path() / "out").c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX), 0);
  const pid_t pid = spawnIllum(dir.path(), "render", "box.obj", "-o", "out/x.exr", "--preview",
                               "out/x.png", "--res", "16x16", "--spp", "1");
  ASSERT_GE(pid, 0);
  // The render itself takes well under a second; give it two, then check it is still waiting.
  ::usleep(2000000);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "it finished while the lock was held";
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "x.exr"));
  ::close(held);
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "x.exr"));
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "x.png"));
}

TEST(Cli, ReadmeCommandsWork) {
  std::ifstream readme(std::string(ILLUM_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(readme) << "README.md";
  std::string line;
  int commands = 0;
  while (std::getline(readme, line)) {
    const std::string prefix = "build/bin/illum";
    if (line.rfind(prefix, 0) != 0) continue;
    std::string args = line.substr(prefix.size());
    if (auto hash = args.find("  #"); hash != std::string::npos) args = args.substr(0, hash);
    CommandResult r = run(args, ILLUM_SOURCE_DIR);
    EXPECT_EQ(r.code, 0) << line << "\n" << r.output;
    ++commands;
  }
  EXPECT_GE(commands, 5);
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// The same OBJ under the three policies (README, "Material policies"): three different images,
// each EXR naming its policy; an unknown policy is a usage error.
TEST(Cli, PoliciesRenderTheSameObjDifferentlyAndTheExrSaysWhich) {
  TempDir dir;
  dir.write("p.mtl",
            "newmtl shiny\nKa 0.9 0.9 0.9\nKd 0.6 0.3 0.2\nKs 0.5 0.5 0.5\nNs 300\nillum 3\n"
            "newmtl metal\nKd 0.9 0.7 0.3\nPr 0.35\nPm 1\n");
  dir.write("p.obj",
            "mtllib p.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 1.2 -1 0\nv 3 -1 0\n"
            "v 3 1 0\nv 1.2 1 0\nusemtl shiny\nf 1 2 3 4\nusemtl metal\nf 5 6 7 8\n");
  std::map<std::string, ImageRGBA> images;
  for (const char* policy : {"physical", "classic", "blender"}) {
    const std::string out = std::string(policy) + ".exr";
    CommandResult r = run("render p.obj -o " + out + " --spp 4 --res 32x16 --policy " + policy +
                              " --set render.ambient=0.3 --quiet",
                          dir.path());
    ASSERT_EQ(r.code, 0) << policy << ": " << r.output;
    std::map<std::string, std::string> meta;
    ASSERT_EQ(readExr(dir.path() / out, images[policy], &meta), "");
    EXPECT_EQ(meta["illum/policy"], policy);
  }
  auto differ = [](const ImageRGBA& a, const ImageRGBA& b) {
    double d = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
      d = std::max(d, double(std::fabs(a.pixels[i] - b.pixels[i])));
    return d > 0.01;
  };
  EXPECT_TRUE(differ(images["physical"], images["classic"]));
  EXPECT_TRUE(differ(images["physical"], images["blender"]));
  EXPECT_TRUE(differ(images["classic"], images["blender"]));
  // The scene file's key does the same; a wrong name is refused.
  dir.write("p.toml",
            "obj = \"p.obj\"\n[render]\nwidth = 32\nheight = 16\nspp = 4\n"
            "policy = \"blender\"\n");
  ASSERT_EQ(run("render p.toml -o file.exr --quiet", dir.path()).code, 0);
  ImageRGBA fromFile;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "file.exr", fromFile, &meta), "");
  EXPECT_EQ(meta["illum/policy"], "blender");
  EXPECT_NE(run("render p.obj --policy cycles --quiet", dir.path()).code, 0);
  // illum info says why the metal is PBR and lists its lobes.
  CommandResult info = run("info p.obj", dir.path());
  EXPECT_NE(info.output.find("PBR: Pr, Pm select the metal/rough model"), std::string::npos)
      << info.output;
  EXPECT_NE(info.output.find("GGX specular"), std::string::npos) << info.output;
  CommandResult classic = run("info p.obj --policy classic", dir.path());
  EXPECT_NE(classic.output.find("policy 'classic'"), std::string::npos) << classic.output;
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

using namespace cli_support;
using testing::TempDir;

// Every string attribute a render writes, each with the value the command implies (README,
// Output): the provenance a golden-image CI or a farm reads back.
TEST(Cli, EveryMetadataKeyOfARenderHasItsValue) {
  TempDir dir;
  dir.write("box.obj", kBox);
  dir.write("box.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
  dir.write("scene.toml",
            "obj = \"box.obj\"\n[render]\nwidth = 16\nheight = 16\nspp = 1\n"
            "[environment]\ncolor = [0.5, 0.5, 0.5]\n");
  const CommandResult r =
      run("render scene.toml -o out.exr --res 20x10 --spp 3 --seed 5 --threads 2 --max-depth 7 -q",
          dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  ImageRGBA img;
  std::map<std::string, std::string> meta;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img, &meta), "");
  const std::map<std::string, std::string> exact = {
      {"illum/aovs", "none"},
      {"illum/clampIndirect", "off"},
      {"illum/complete", "true"},
      {"illum/environment", "uniform radiance 0.5"},
      {"illum/host", hostName()},
      {"illum/maxDepth", "7"},
      {"illum/noiseThreshold", "off"},
      {"illum/ocioConfig", "illum-cg-config-v1"},
      {"illum/policy", "physical"},
      {"illum/region", "0 0 20 10"},
      {"illum/sampler", "sobol"},
      {"illum/samples", "0 3"},
      {"illum/samplesDone", "3"},
      {"illum/samplesTotal", "600"},
      {"illum/seed", "5"},
      {"illum/spp", "3"},
      {"illum/sppRequested", "3"},
      {"illum/threads", "2"},
      {"illum/version", ILLUM_VERSION},
      {"illum/workingColorSpace", "Linear Rec.709 (sRGB)"},
      {"software", std::string("illum ") + ILLUM_VERSION},
  };
  for (const auto& [key, value] : exact) EXPECT_EQ(meta[key], value) << key;
  EXPECT_NE(meta["illum/commandLine"].find("render scene.toml -o out.exr --res 20x10 --spp 3 "
                                           "--seed 5 --threads 2 --max-depth 7 -q"),
            std::string::npos)
      << meta["illum/commandLine"];
  EXPECT_NE(meta["illum/obj"].find("box.obj"), std::string::npos) << meta["illum/obj"];
  EXPECT_NE(meta["illum/scene"].find("scene.toml"), std::string::npos) << meta["illum/scene"];
  EXPECT_TRUE(std::regex_match(meta["illum/sceneHash"], std::regex("[0-9a-f]{16}")))
      << meta["illum/sceneHash"];
  EXPECT_TRUE(std::regex_match(meta["illum/renderSeconds"], std::regex("[0-9]+\\.[0-9]{3}")))
      << meta["illum/renderSeconds"];
  // OpenEXR's capDate (what OIIO shows as DateTime), in UTC.
  EXPECT_TRUE(std::regex_match(meta["capDate"], std::regex("20[0-9]{2}:[01][0-9]:[0-3][0-9] "
                                                           "[0-2][0-9]:[0-5][0-9]:[0-5][0-9]")))
      << meta["capDate"];
  // Nothing unexpected: a new key gets its assertion here.
  for (const auto& [key, value] : meta)
    EXPECT_TRUE(exact.count(key) || key == "illum/commandLine" || key == "illum/obj" ||
                key == "illum/scene" || key == "illum/sceneHash" || key == "illum/renderSeconds" ||
                key == "capDate")
        << "unasserted key " << key << " = " << value;
  // The same scene hash for the same scene, another for another seed's same scene (the seed
  // is not part of the scene), and another when the MTL changes.
  const std::string hash = meta["illum/sceneHash"];
  ASSERT_EQ(run("render scene.toml -o two.exr --res 20x10 --spp 1 --seed 9 -q", dir.path()).code,
            0);
  std::map<std::string, std::string> two;
  ASSERT_EQ(readExr(dir.path() / "two.exr", img, &two), "");
  EXPECT_EQ(two["illum/sceneHash"], hash);
  dir.write("box.mtl", "newmtl red\nKd 0.7 0.1 0.1\n");
  ASSERT_EQ(run("render scene.toml -o three.exr --res 20x10 --spp 1 -q", dir.path()).code, 0);
  std::map<std::string, std::string> three;
  ASSERT_EQ(readExr(dir.path() / "three.exr", img, &three), "");
  EXPECT_NE(three["illum/sceneHash"], hash);
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

using namespace cli_support;
using testing::TempDir;

// Soak finding (bench/results/fuzzing-2026-12-15.md): a blurred lookup (-texres, sharpness) with
// a degenerate footprint made OpenImageIO abort (adjust_blur: majorlength > 0 && minorlength > 0):
// `-s 1 0 1` leaves only ds, a uv constant along one axis does the same. Each renders, exit 0.
TEST(Cli, DegenerateTextureFootprintsWithABlurDoNotAbort) {
  TempDir dir;
  std::filesystem::copy_file(
      std::filesystem::path(ILLUM_SOURCE_DIR) / "scenes/texture-gallery/textures/quadrants.png",
      dir.path() / "q.png");
  dir.write("quad.obj",
            "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0.5\nvt 1 0.5\n"
            "vt 1 0.5\nvt 0 0.5\nvn 0 0 1\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
  for (const std::string options :
       {"-texres 8 -s 1 0 1", "-texres 8 -s 0 1 1", "-texres 8 -s 0 0 1", "-texres 4",
        "-texres 8 -s 1e30 1e30 1", "-texres 8 -s 1e-30 1e-30 1"}) {
    dir.write("m.mtl", "newmtl m\nKd 1 1 1\nmap_Kd " + options + " q.png\n");
    const CommandResult r = run("render quad.obj -o out.exr --res 16x16 --spp 2 -q", dir.path());
    EXPECT_EQ(r.code, 0) << options << "\n" << r.output;
  }
}

}  // namespace
}  // namespace illum
