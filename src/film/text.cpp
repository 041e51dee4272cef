#include "film/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

namespace illum {
namespace {

// One code point from UTF-8 at s[i] (advancing i); malformed bytes become U+FFFD.
uint32_t nextCodePoint(const std::string& s, size_t& i) {
  const auto byte = [&](size_t k) { return uint32_t(uint8_t(s[k])); };
  const uint32_t b0 = byte(i);
  int extra = -1;  // continuation bytes
  if (b0 < 0x80)
    extra = 0;
  else if ((b0 >> 5) == 0x6)
    extra = 1;
  else if ((b0 >> 4) == 0xe)
    extra = 2;
  else if ((b0 >> 3) == 0x1e)
    extra = 3;
  if (extra < 0 || i + size_t(extra) >= s.size()) {
    ++i;
    return 0xfffd;
  }
  uint32_t cp = extra == 0 ? b0 : b0 & (0x3fu >> extra);
  for (int k = 1; k <= extra; ++k) {
    const uint32_t b = byte(i + size_t(k));
    if ((b >> 6) != 0x2) {
      i += size_t(k);
      return 0xfffd;
    }
    cp = (cp << 6) | (b & 0x3f);
  }
  i += size_t(extra) + 1;
  return cp;
}

// A font file, or a name ("DejaVuSans") looked up as <name>.ttf/.otf under the usual font
// folders; "" when there is none.
std::string findFont(const std::string& font) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(font, ec)) return font;
  if (font.empty() || font.find('/') != std::string::npos) return {};
  std::vector<fs::path> roots = {"/usr/share/fonts", "/usr/local/share/fonts"};
  if (const char* home = std::getenv("HOME")) roots.push_back(fs::path(home) / ".fonts");
  for (const fs::path& root : roots) {
    for (fs::recursive_directory_iterator
             it(root, fs::directory_options::skip_permission_denied, ec),
         end;
         it != end; it.increment(ec)) {
      if (ec) break;
      const fs::path& p = it->path();
      if ((p.extension() == ".ttf" || p.extension() == ".otf") && p.stem() == font &&
          it->is_regular_file(ec))
        return p.string();
    }
    ec.clear();
  }
  return {};
}

}  // namespace

namespace {

// FreeType's library and the faces opened so far, by font name (a font file's face is opened
// once per process, not once per label line; a sheet draws three lines per cell on every pass).
// FreeType objects are not thread-safe: every use is under the mutex.
struct FontCache {
  std::mutex mutex;
  FT_Library library = nullptr;
  std::map<std::string, FT_Face> faces;  // by the name asked for; null: could not be opened
  std::map<std::string, std::string> errors;
  ~FontCache() {
    for (auto& [name, face] : faces)
      if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
  // The face for `font`, or null with *error; the answer is kept either way.
  FT_Face face(const std::string& font, std::string* error) {
    if (auto it = faces.find(font); it != faces.end()) {
      *error = errors[font];
      return it->second;
    }
    FT_Face f = nullptr;
    if (const std::string file = findFont(font); file.empty()) {
      *error = fmt::format("cannot draw text with font '{}': no such font file", font);
    } else if (!library && FT_Init_FreeType(&library)) {
      library = nullptr;
      *error = "cannot draw text: FreeType did not start";
    } else if (FT_New_Face(library, file.c_str(), 0, &f)) {
      f = nullptr;
      *error = fmt::format("cannot draw text with font '{}': not a font FreeType reads", font);
    }
    faces[font] = f;
    errors[font] = *error;
    return f;
  }
};

FontCache& fontCache() {
  static FontCache cache;
  return cache;
}

}  // namespace

std::string drawTextFreeType(ImageRGBA& image, int x, int y, const std::string& text, int size,
                             const Vec3f& color, const std::string& fontFile) {
  if (image.width <= 0 || image.height <= 0) return "drawText: empty image";
  if (size <= 0 || size > 4096) return fmt::format("drawText: bad text size {}", size);
  FontCache& cache = fontCache();
  std::lock_guard lock(cache.mutex);
  std::string error;
  const FT_Face face = cache.face(fontFile, &error);
  if (!face) return error;
  if (FT_Set_Pixel_Sizes(face, 0, FT_UInt(size)))
    return fmt::format("cannot draw text with font '{}' at {} pixels", fontFile, size);
  const bool kerning = FT_HAS_KERNING(face);
  FT_UInt previous = 0;
  long penX = long(x) * 64;  // 26.6 fixed point
  for (size_t i = 0; i < text.size();) {
    const FT_UInt glyph = FT_Get_Char_Index(face, nextCodePoint(text, i));
    if (kerning && previous && glyph) {
      FT_Vector delta;
      if (!FT_Get_Kerning(face, previous, glyph, FT_KERNING_DEFAULT, &delta)) penX += delta.x;
    }
    previous = glyph;
    if (FT_Load_Glyph(face, glyph, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = face->glyph;
    const FT_Bitmap& bm = g->bitmap;
    const int left = int(penX >> 6) + g->bitmap_left, top = y - g->bitmap_top;
    for (unsigned row = 0; row < bm.rows; ++row) {
      const int py = top + int(row);
      if (py < 0 || py >= image.height) continue;
      for (unsigned col = 0; col < bm.width; ++col) {
        const int px = left + int(col);
        if (px < 0 || px >= image.width) continue;
        const float a = float(bm.buffer[row * unsigned(bm.pitch) + col]) / 255.0f;
        if (a <= 0) continue;
        float* p = image.at(px, py);
        for (int c = 0; c < 3; ++c) p[c] = p[c] * (1 - a) + color[c] * a;
        p[3] = p[3] * (1 - a) + a;
      }
    }
    penX += g->advance.x;
  }
  return {};
}

}  // namespace illum
