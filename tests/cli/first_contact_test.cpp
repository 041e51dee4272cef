// First contact with bare OBJs no one here wrote: empty scenes and wide encodings are refused
// with the reason, a face with a bad vt/vn keeps its positions.
#include <gtest/gtest.h>

#include "cli_support.h"
#include "film/exr_io.h"
#include "test_scene.h"

namespace illum {
namespace {

using namespace cli_support;
using testing::TempDir;

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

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
  const struct {
    const char* file;
    const char* says;
  } cases[] = {{"lines.obj", "only points and lines"},
               {"skipped.obj", "every face was skipped"},
               {"nothing.obj", "no faces"},
               {"curves.obj", "free-form"}};
  for (const auto& c : cases) {
    const CommandResult r =
        run(std::string("render ") + c.file + " -o out.exr --res 8x8 --spp 1", dir.path());
    EXPECT_EQ(r.code, 2) << c.file << "\n" << r.output;
    EXPECT_NE(r.output.find("nothing to render"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.file << "\n" << r.output;
  }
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

}  // namespace
}  // namespace illum
