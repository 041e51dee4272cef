// Truncated and corrupted PNG and JPEG textures (reliability issue #11, defect 8) are refused
// with the map's file:line and never converted into the cache: OpenImageIO 2.4 reads a JPEG
// cut short without an error, and a PNG's decoder errors used to span several lines.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include "texture/image_check.h"
#include "texture/texture_cache.h"
#include "texture/textures.h"
#include "texture_test_util.h"

namespace illum {
namespace {

using testing::TempDir;

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeAll(const std::string& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// A 128x128 noisy image (noise keeps the compressed data large enough to cut in the middle).
void writeNoise(const std::string& path) {
  testing::writeImage(path, 128, 128, 3, OIIO::TypeDesc::UINT8, [](int x, int y, int c) {
    return float((x * 73 + y * 151 + c * 29 + (x * y) % 17) % 256);
  });
}

TextureMap mapOf(const std::string& file) {
  TextureMap m;
  m.keyword = "map_Kd";
  m.file = std::filesystem::path(file).filename().string();
  m.resolvedPath = file;
  m.loc.line = 4;
  return m;
}

size_t cachedFiles(const std::filesystem::path& dir) {
  size_t n = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    n += it->path().extension() == ".tx";
  return n;
}

// Adds `file` as a map_Kd with a fresh cache in `dir`; returns its id, with its diagnostics
// in *d and what was written to stderr meanwhile in *err.
int addCapturingStderr(const TempDir& dir, const std::string& file, Diagnostics* d,
                       std::string* err) {
  const auto stderrFile = dir.path() / "stderr.txt";
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(stderrFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return -2;
  ::dup2(fd, 2);
  int id;
  {
    TextureCache cache(dir.path() / "cache");
    Textures tex(&cache);
    id = tex.add(mapOf(file), TextureRole::Color, *d, {"scene.mtl"});
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  ::close(fd);
  *err = readAll(stderrFile.string());
  return id;
}

TEST(DamagedImages, WholeFilesPassTheStructureCheck) {
  TempDir dir;
  for (const char* name : {"a.png", "a.jpg"}) {
    writeNoise(dir.file(name));
    EXPECT_EQ(imageFileDamage(dir.file(name)), "") << name;
  }
  EXPECT_EQ(imageBytesDamage("not an image"), "");
  // Data after JPEG's end-of-image marker (camera trailers) is not damage.
  writeAll(dir.file("trailer.jpg"), readAll(dir.file("a.jpg")) + "TRAILER DATA");
  EXPECT_EQ(imageFileDamage(dir.file("trailer.jpg")), "");
}

TEST(DamagedImages, TruncationsAreFound) {
  TempDir dir;
  writeNoise(dir.file("a.png"));
  writeNoise(dir.file("a.jpg"));
  const std::string png = readAll(dir.file("a.png")), jpg = readAll(dir.file("a.jpg"));
  ASSERT_GT(png.size(), 1000u);
  ASSERT_GT(jpg.size(), 1000u);
  for (size_t cut : {png.size() / 2, png.size() - 12, png.size() - 1, size_t(20)})
    EXPECT_NE(imageBytesDamage(std::string_view(png).substr(0, cut)).find("PNG file is truncated"),
              std::string::npos)
        << cut;
  for (size_t cut : {jpg.size() / 2, jpg.size() - 2, jpg.size() - 1, size_t(400)})
    EXPECT_NE(imageBytesDamage(std::string_view(jpg).substr(0, cut)).find("JPEG file is truncated"),
              std::string::npos)
        << cut;
}

// The map is refused with a warning at the MTL line that names it, and nothing is cached; a
// PNG whose compressed data is corrupted (not truncated) is refused with the decoder's error,
// on one line.
TEST(DamagedImages, DamagedTexturesWarnAtTheirMapLineAndAreNotCached) {
  TempDir dir;
  writeNoise(dir.file("whole.png"));
  writeNoise(dir.file("whole.jpg"));
  const std::string png = readAll(dir.file("whole.png")), jpg = readAll(dir.file("whole.jpg"));
  writeAll(dir.file("cut.png"), std::string_view(png).substr(0, png.size() / 2));
  writeAll(dir.file("cut.jpg"), std::string_view(jpg).substr(0, jpg.size() / 2));
  std::string corrupt = png;
  for (size_t i = png.size() / 3; i + 16 < png.size(); i += 211) corrupt[i] ^= 0x5a;
  writeAll(dir.file("corrupt.png"), corrupt);

  const auto cacheDir = dir.path() / "cache";
  TextureCache cache(cacheDir);
  Textures tex(&cache);
  for (const char* name : {"cut.png", "cut.jpg", "corrupt.png"}) {
    Diagnostics d;
    EXPECT_EQ(tex.add(mapOf(dir.file(name)), TextureRole::Color, d, {"scene.mtl"}), -1) << name;
    ASSERT_EQ(d.warningCount(), 1u) << name;
    const Diagnostic w = d.all()[0];
    EXPECT_EQ(w.file, "scene.mtl");
    EXPECT_EQ(w.line, 4);
    EXPECT_NE(w.message.find(name), std::string::npos) << w.message;
    EXPECT_NE(w.message.find("the map is ignored"), std::string::npos) << w.message;
    EXPECT_EQ(w.message.find('\n'), std::string::npos) << w.message;
    if (std::string(name).starts_with("cut")) {
      EXPECT_NE(w.message.find("truncated"), std::string::npos) << w.message;
    }
  }
  EXPECT_EQ(cachedFiles(cacheDir), 0u);
  // The whole files still convert.
  Diagnostics d;
  EXPECT_GE(tex.add(mapOf(dir.file("whole.png")), TextureRole::Color, d, {"scene.mtl"}), 0);
  EXPECT_GE(tex.add(mapOf(dir.file("whole.jpg")), TextureRole::Color, d, {"scene.mtl"}), 0);
  EXPECT_EQ(d.warningCount(), 0u);
  EXPECT_EQ(cachedFiles(cacheDir), 2u);
}

// A PNG cut short in a chunk before its image data: refused with our message alone. OpenImageIO
// reads the header with libpng's own error handler in place, which printed "libpng error: ..."
// on stderr beside the warning (and broke --progress json).
TEST(DamagedImages, ACutHeaderSaysNothingOnStderr) {
  TempDir dir;
  writeNoise(dir.file("whole.png"));
  const std::string png = readAll(dir.file("whole.png"));
  // Past the signature and IHDR (33 bytes), inside the next chunk's data.
  writeAll(dir.file("header.png"), std::string_view(png).substr(0, 45));
  ASSERT_NE(imageBytesDamage(std::string_view(png).substr(0, 45)), "");
  Diagnostics d;
  std::string err;
  EXPECT_EQ(addCapturingStderr(dir, dir.file("header.png"), &d, &err), -1);
  ASSERT_EQ(d.warningCount(), 1u);
  EXPECT_NE(d.all()[0].message.find("truncated"), std::string::npos) << d.all()[0].message;
  EXPECT_EQ(err, "");
}

// A PNG's chunks: (type, data), in order.
std::vector<std::pair<std::string, std::string>> pngChunks(const std::string& png) {
  std::vector<std::pair<std::string, std::string>> chunks;
  for (size_t i = 8; i + 12 <= png.size();) {
    const uint32_t n = uint32_t(uint8_t(png[i])) << 24 | uint32_t(uint8_t(png[i + 1])) << 16 |
                       uint32_t(uint8_t(png[i + 2])) << 8 | uint32_t(uint8_t(png[i + 3]));
    chunks.emplace_back(png.substr(i + 4, 4), png.substr(i + 8, n));
    i += 12 + n;
  }
  return chunks;
}
// The PNG of those chunks, each with its right CRC unless `badCrc` names its type.
std::string pngOf(const std::vector<std::pair<std::string, std::string>>& chunks,
                  const std::string& badCrc = "") {
  std::string out("\x89PNG\r\n\x1a\n", 8);
  auto be = [&](uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
  };
  for (const auto& [type, data] : chunks) {
    be(uint32_t(data.size()));
    const std::string body = type + data;
    out += body;
    uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()));
    be(uint32_t(type == badCrc ? crc ^ 1u : crc));
  }
  return out;
}

// Damage inside a PNG's data (a chunk's CRC, its compressed stream, too little data for its
// size) is found before the image is decoded, and refused with our one warning: libpng's own
// error handler printed "libpng error: IDAT: CRC error" and the like on stderr, a line that
// was not JSON under --progress json. The structure check alone (not decoding) passes them. (A
// conversion first reads a PNG with libpng under handlers of our own, png_decode.h: that read
// fails, silently, and the check then names the damage, also of a chunk libpng only warns about,
// an ancillary chunk's CRC after the image data.)
TEST(DamagedImages, DamagedImageDataIsFoundBeforeDecodingAndSaysNothingOnStderr) {
  TempDir dir;
  writeNoise(dir.file("whole.png"));
  const std::string png = readAll(dir.file("whole.png"));
  auto chunks = pngChunks(png);
  ASSERT_EQ(pngOf(chunks), png);
  EXPECT_EQ(imageBytesDamage(png, true), "");
  size_t idat = 0;
  while (idat < chunks.size() && chunks[idat].first != "IDAT") ++idat;
  ASSERT_LT(idat, chunks.size());

  auto badStream = chunks;
  badStream[idat].second[0] = char(0x7f);  // not a zlib header
  auto little = chunks;
  const std::string row(200, '\0');  // 200 bytes of the 128 x (1 + 384) the header needs
  std::vector<Bytef> packed(compressBound(uLong(row.size())));
  uLongf packedSize = uLongf(packed.size());
  ASSERT_EQ(compress(packed.data(), &packedSize, reinterpret_cast<const Bytef*>(row.data()),
                     uLong(row.size())),
            Z_OK);
  little[idat].second.assign(reinterpret_cast<const char*>(packed.data()), packedSize);
  for (size_t k = idat + 1; k < little.size() && little[k].first == "IDAT";)
    little.erase(little.begin() + k);
  auto withText = chunks;
  withText.insert(withText.end() - 1, {"tEXt", std::string("Comment\0damaged", 15)});
  const struct {
    const char* name;
    std::string bytes;
    const char* says;
  } cases[] = {{"crc.png", pngOf(chunks, "IDAT"), "'IDAT' chunk at byte"},
               {"text.png", pngOf(withText, "tEXt"), "'tEXt' chunk at byte"},
               {"stream.png", pngOf(badStream), "image data is damaged"},
               {"little.png", pngOf(little), "too little image data (200 of the 49280 bytes"}};
  for (const auto& c : cases) {
    writeAll(dir.file(c.name), c.bytes);
    EXPECT_EQ(imageBytesDamage(c.bytes), "") << c.name << ": the structure is whole";
    EXPECT_NE(imageBytesDamage(c.bytes, true).find(c.says), std::string::npos)
        << c.name << ": " << imageBytesDamage(c.bytes, true);
    Diagnostics d;
    std::string err;
    EXPECT_EQ(addCapturingStderr(dir, dir.file(c.name), &d, &err), -1) << c.name;
    ASSERT_EQ(d.warningCount(), 1u) << c.name;
    EXPECT_NE(d.all()[0].message.find(c.says), std::string::npos) << d.all()[0].message;
    EXPECT_EQ(err, "") << c.name;
  }
}

}  // namespace
}  // namespace illum
