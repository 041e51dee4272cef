// First contact with bare OBJs no one here wrote: empty scenes and wide encodings are refused
// with the reason, a face with a bad vt/vn keeps its positions.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "cli_support.h"
#include "film/exr_io.h"
#include "imaging/imaging.h"
#include "test_scene.h"

namespace illum {
namespace {

using namespace cli_support;
using testing::TempDir;

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// Whether the file starts with OpenEXR's magic number.
bool isOpenExr(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char m[4] = {};
  in.read(reinterpret_cast<char*>(m), 4);
  return m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
}

// UTF-16/32 text of `ascii`, with or without a byte-order mark.
std::string wide(const std::string& ascii, int width, bool bigEndian, bool bom) {
  std::string out;
  auto put = [&](uint32_t c) {
    for (int k = 0; k < width; ++k) {
      const int shift = 8 * (bigEndian ? width - 1 - k : k);
      out.push_back(char((c >> shift) & 0xff));
    }
  };
  if (bom) put(0xfeff);
  for (unsigned char c : ascii) put(c);
  return out;
}

TEST(FirstContact, EmptyScenesAreAnErrorThatSaysWhy) {
  TempDir dir;
  dir.write("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\np 1\n");
  dir.write("skipped.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\nf 0 1 2\n");
  dir.write("nothing.obj", "# only a comment\nv 0 0 0\n");
  dir.write("curves.obj", "v 0 0 0\nv 1 0 0\ncstype bspline\ndeg 1\ncurv 0 1 1 2\nend\n");
  dir.write("empty.obj", "");
  dir.write("point.obj", "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n");
  dir.write("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  // A face of two corners is a skipped face; a bad `l` alone leaves no face at all (the two
  // reasons were swapped).
  dir.write("short.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
  dir.write("badline.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 99\n");
  const struct {
    const char* file;
    const char* says;
  } cases[] = {{"lines.obj", "only points and lines"},
               {"skipped.obj", "every face was skipped"},
               {"nothing.obj", "no faces"},
               {"curves.obj", "free-form"},
               {"empty.obj", "no faces"},
               {"point.obj", "no area (the vertices they use are one point, (1, 2, 3))"},
               {"line.obj", "no area (the vertices they use lie on one line along x)"},
               {"short.obj", "every face was skipped (1 face(s)"},
               {"badline.obj", "no faces (`f` statements) at all"}};
  // `illum info` tells what the render will do: it refuses the scene the same way (it printed
  // a report and exited 0).
  for (const auto& c : cases)
    for (const std::string& command :
         {std::string("render ") + c.file + " -o out.exr --res 8x8 --spp 1",
          std::string("info ") + c.file, std::string("info --json ") + c.file}) {
      const CommandResult r = run(command, dir.path());
      EXPECT_EQ(r.code, 2) << command << "\n" << r.output;
      EXPECT_NE(r.output.find("nothing to render"), std::string::npos) << r.output;
      EXPECT_NE(r.output.find(c.says), std::string::npos) << command << "\n" << r.output;
    }
  const CommandResult skipped = run("info skipped.obj", dir.path());
  EXPECT_NE(skipped.output.find("skipped.obj:4"), std::string::npos)
      << "the warnings that say why come first\n"
      << skipped.output;
  EXPECT_EQ(skipped.output.find("materials "), std::string::npos) << "no report\n"
                                                                  << skipped.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out.exr")) << "no blank image";
}

TEST(FirstContact, WideEncodingsAreRefusedWithTheirName) {
  TempDir dir;
  const struct {
    int width;
    bool big, bom;
    const char* name;
  } cases[] = {{2, false, true, "UTF-16 little-endian"},  {2, true, true, "UTF-16 big-endian"},
               {2, false, false, "UTF-16 little-endian"}, {2, true, false, "UTF-16 big-endian"},
               {4, false, true, "UTF-32 little-endian"},  {4, true, false, "UTF-32 big-endian"}};
  for (const auto& c : cases) {
    dir.write("w.obj", wide(kTriangle, c.width, c.big, c.bom));
    for (const char* command : {"render w.obj -o out.exr --res 8x8 --spp 1", "info w.obj"}) {
      const CommandResult r = run(command, dir.path());
      EXPECT_EQ(r.code, 2) << c.name << "\n" << r.output;
      EXPECT_NE(r.output.find(c.name), std::string::npos) << command << "\n" << r.output;
      EXPECT_NE(r.output.find("iconv"), std::string::npos) << r.output;
    }
  }
  // UTF-8 (with a BOM, or with non-ASCII names) is read as before.
  dir.write("u8.obj", "\xef\xbb\xbf" + kTriangle);
  EXPECT_EQ(run("render u8.obj -o out.exr --res 8x8 --spp 1 -q", dir.path()).code, 0);
}

TEST(FirstContact, AFaceWithABadNormalOrUvIndexKeepsItsPositions) {
  TempDir dir;
  // 32 faces referring to normals and texture coordinates the file never defines.
  std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n";
  for (int i = 0; i < 16; ++i) obj += "f 1/1/7 2/2/7 3/3/7\nf 1//9 3//9 4//9\n";
  dir.write("partial.obj", obj);
  const CommandResult r =
      run("render partial.obj -o out.exr --res 16x16 --spp 2 --progress none", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("keeps its positions without normals"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("keeps its positions without texture coordinates"), std::string::npos)
      << r.output;
  ImageRGBA img;
  ASSERT_EQ(readExr(dir.path() / "out.exr", img), "");
  double coverage = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) coverage += img.at(x, y)[3];
  EXPECT_GT(coverage, 16.0) << "the quad is there";
}

TEST(FirstContact, OutputsAreTheFormatTheirNameSays) {
  TempDir dir;
  dir.write("t.obj", kTriangle);
  for (const char* name : {"x.png", "x.jpg", "x.jpeg", "x.tif", "x.TIFF"}) {
    const CommandResult r =
        run(std::string("render t.obj --res 16x12 --spp 1 --progress none -o ") + name, dir.path());
    ASSERT_EQ(r.code, 0) << name << "\n" << r.output;
    EXPECT_EQ(r.output.find(std::string(name) + " and "), std::string::npos)
        << "one file, named once: " << r.output;
    ImageRGBA img;
    ImageFileInfo info;
    ASSERT_EQ(readImage(dir.path() / name, img, &info), "") << name;
    EXPECT_EQ(img.width, 16);
    EXPECT_FALSE(isOpenExr(dir.path() / name)) << name << " is not EXR data under another name";
  }
  ASSERT_EQ(run("render t.obj --res 16x12 --spp 1 -q -o x.exr", dir.path()).code, 0);
  EXPECT_TRUE(isOpenExr(dir.path() / "x.exr"));
  for (const char* name : {"x.hdr", "x.bmp", "x"}) {
    const CommandResult r =
        run(std::string("render t.obj --res 16x12 --spp 1 -o ") + name, dir.path());
    EXPECT_EQ(r.code, 1) << name << "\n" << r.output;
    EXPECT_NE(r.output.find("-o takes .exr"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / name));
  }
  const CommandResult aov =
      run("render t.obj --res 16x12 --spp 1 --aov albedo -o a.png", dir.path());
  EXPECT_EQ(aov.code, 1);
  EXPECT_NE(aov.output.find("AOVs need an EXR"), std::string::npos) << aov.output;
}

TEST(FirstContact, ABrokenOcioConfigFailsBeforeTheRender) {
  TempDir dir;
  dir.write("t.obj", kTriangle);
  dir.write("bad.ocio", "ocio_profile_version: 2\nroles: [\n");
  for (const std::string& env : {std::string("OCIO=bad.ocio"), std::string("OCIO=missing.ocio")}) {
    const CommandResult r =
        runWith(env, "render t.obj --res 16x12 --spp 1 --preview p.png -o x.exr", dir.path());
    EXPECT_EQ(r.code, 1) << env << "\n" << r.output;
    EXPECT_NE(r.output.find("OCIO"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("triangles"), std::string::npos) << "nothing was loaded: " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.exr"));
  }
}

TEST(FirstContact, InfoAndRenderGiveTheSameCodeForTheSameMistake) {
  TempDir dir;
  dir.write("t.obj", kTriangle);
  dir.write("s.toml", "obj = \"t.obj\"\n[render]\nbogus = 1\n");
  for (const char* args : {"t.obj --set render.bogus=1", "t.obj --set noequals",
                           "t.obj --set render.spp=0", "s.toml", "missing.obj"}) {
    const int render = run(std::string("render ") + args + " -o x.exr -q", dir.path()).code;
    const int info = run(std::string("info ") + args, dir.path()).code;
    EXPECT_EQ(render, info) << args;
    EXPECT_NE(render, 0) << args;
  }
}

// The render's first line counts the model as illum info does: the default studio's ground (two
// triangles, one material) is said apart (the corpus teapot was "6322 triangles, 2 materials").
TEST(FirstContact, TheStartLineCountsTheModelNotTheStudioGround) {
  TempDir dir;
  dir.write("t.obj", kTriangle);
  const CommandResult r =
      run("render t.obj -o x.exr --res 8x8 --spp 1 --progress none", dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(": 1 triangles, 1 materials (and the studio's ground), "),
            std::string::npos)
      << r.output;
  const CommandResult info = run("info t.obj", dir.path());
  EXPECT_NE(info.output.find("1 triangles"), std::string::npos) << info.output;
  // An MTL given as the scene is read as TOML, and the syntax error says what it is not.
  dir.write("m.mtl", "newmtl red\nKd 1 0 0\n");
  const CommandResult mtl = run("render m.mtl -o x.exr --progress none", dir.path());
  EXPECT_EQ(mtl.code, 2) << mtl.output;
  EXPECT_NE(mtl.output.find("(a '.mtl' file is neither a scene file (.toml) nor an OBJ (.obj); "
                            "`illum lookdev` shows an MTL library's materials)"),
            std::string::npos)
      << mtl.output;
  // A --search-path that does not exist is said (it was accepted silently).
  const CommandResult search = run(
      "render t.obj -o x.exr --res 8x8 --spp 1 --progress none --search-path nowhere", dir.path());
  EXPECT_EQ(search.code, 0) << search.output;
  EXPECT_NE(search.output.find("warning: --search-path nowhere: no such folder"), std::string::npos)
      << search.output;
}

// A mistyped command is named, with the closest one; `--name=` with nothing after it is a usage
// error. Both said only "A subcommand is required", and CLI11 took the word after `--name=` as
// its value: `farm slurm ... --job-name= --dry-run` submitted the jobs for real.
TEST(FirstContact, MistypedCommandsAndEmptyValuesAreUsageErrors) {
  TempDir dir;
  dir.write("t.obj", kTriangle);
  const CommandResult typo = run("rendr t.obj -o x.exr", dir.path());
  EXPECT_EQ(typo.code, 1);
  EXPECT_NE(typo.output.find("unknown command 'rendr' (did you mean 'render'?)"), std::string::npos)
      << typo.output;
  const CommandResult option = run("-v", dir.path());
  EXPECT_EQ(option.code, 1);
  EXPECT_NE(option.output.find("unknown option '-v'"), std::string::npos) << option.output;
  for (const char* args : {"render t.obj --res= -o x.exr", "render t.obj --preview= x.png",
                           "farm slurm t.obj -o f.exr --tiles 2 --job-name= --dry-run"}) {
    const CommandResult r = run(args, dir.path());
    EXPECT_EQ(r.code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("= needs a value after '='"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.exr"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "f.exr.farm"));
}

// The repository stands alone: every repository path that README.md, bench/README.md and
// docs/ cite (in `code` or a link) exists.
TEST(FirstContact, EveryPathTheDocumentsCiteExists) {
  namespace fs = std::filesystem;
  const fs::path root(ILLUM_SOURCE_DIR);
  std::vector<fs::path> documents = {root / "README.md", root / "bench" / "README.md"};
  for (const auto& e : fs::directory_iterator(root / "docs"))
    if (e.path().extension() == ".md") documents.push_back(e.path());
  const std::regex cited(R"(`([^`\s]+)`|\]\(([^)\s]+)\))");
  const char* prefixes[] = {"src/",   "docs/",   "tools/",   "scenes/",           "tests/",
                            "bench/", "config/", "shaders/", "reference_images/", ".ci/"};
  int checked = 0;
  for (const fs::path& doc : documents) {
    std::ifstream in(doc);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    for (std::sregex_iterator it(text.begin(), text.end(), cited), end; it != end; ++it) {
      std::string p = (*it)[1].matched ? (*it)[1].str() : (*it)[2].str();
      p = p.substr(0, p.find('#'));
      while (!p.empty() && std::string(",.;:").find(p.back()) != std::string::npos) p.pop_back();
      bool repoPath = false;
      for (const char* prefix : prefixes) repoPath |= p.rfind(prefix, 0) == 0;
      // Placeholders and patterns (<name>, NAME, *.cpp, ${...}) are not paths.
      if (!repoPath || p.find_first_of("*<>{}$") != std::string::npos ||
          p.find("NAME") != std::string::npos)
        continue;
      ++checked;
      EXPECT_TRUE(fs::exists(root / p)) << doc.filename() << " cites " << p;
    }
  }
  EXPECT_GT(checked, 30);
}

// A hostile OBJ stays within bounded memory: one `mtllib` line naming 20,000 libraries (none
// there) is read in linear memory and each is said to be missing (the first 1000 listed, the
// rest counted: core/diagnostics.h's kKeptPerCategory). Every name carried a copy of
// the whole line, so memory grew as the square of the names (20,000 names: 3.6 GB; 200,000
// were killed by the OOM killer at 24 GB).
TEST(FirstContact, ALineOfManyLibraryNamesTakesLinearMemory) {
  TempDir dir;
  std::string line = "mtllib";
  for (int i = 0; i < 20000; ++i) line += " lib" + std::to_string(i) + ".mtl";
  dir.write("many.obj", line + "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const CommandResult r = runWith("ulimit -v 1500000;", "info many.obj --json", dir.path());
  ASSERT_EQ(r.code, 0) << r.output.substr(0, 2000);
  EXPECT_NE(r.output.find("material library 'lib999.mtl' not found"), std::string::npos);
  EXPECT_EQ(r.output.find("material library 'lib1000.mtl' not found"), std::string::npos);
  EXPECT_NE(r.output.find("\"mtl-missing\": 19000"), std::string::npos);
  EXPECT_NE(r.output.find("\"warning_count\": 20001"), std::string::npos)  // and the studio's
      << r.output.substr(r.output.size() - 400);
}

}  // namespace
}  // namespace illum
