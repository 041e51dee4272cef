// Label text with FreeType (film/text.h): where the glyphs land, their colour and alpha, and
// the errors.
#include "film/text.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace illum {
namespace {

const char* kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";  // fonts-dejavu-core

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int count = 0;
};

// The pixels text changed in an image that was all (0, 0, 0, 0).
Box drawn(const ImageRGBA& im) {
  Box b;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.at(x, y)[3] > 0) {
        b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
        ++b.count;
      }
  return b;
}

TEST(Text, GlyphsSitOnTheBaselineFromTheLeftEndInTheColour) {
  ASSERT_TRUE(std::filesystem::exists(kFont));
  ImageRGBA im(200, 60);
  ASSERT_EQ(drawTextFreeType(im, 10, 40, "HIH", 20, Vec3f(1.0f, 0.25f, 0.0f), kFont), "");
  const Box b = drawn(im);
  ASSERT_GT(b.count, 40);
  // Capitals without descenders: from about 0.73 em above the baseline down to it.
  EXPECT_GE(b.x0, 10);
  EXPECT_LE(b.x0, 13);
  EXPECT_LE(b.y1, 40);
  EXPECT_GE(b.y1, 38);
  EXPECT_GE(b.y0, 40 - 20);
  EXPECT_LE(b.y0, 40 - 12);
  EXPECT_GT(b.x1, b.x0 + 25);  // three letters, advancing to the right
  EXPECT_LT(b.x1, 10 + 3 * 20);
  // Fully covered pixels take the colour and alpha 1; colour channels keep their ratio.
  int full = 0;
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x) {
      const float* p = im.at(x, y);
      if (p[3] >= 1.0f) {
        ++full;
        EXPECT_FLOAT_EQ(p[0], 1.0f);
        EXPECT_FLOAT_EQ(p[1], 0.25f);
        EXPECT_FLOAT_EQ(p[2], 0.0f);
      }
    }
  EXPECT_GT(full, 20);
}

TEST(Text, ClipsAtTheEdgesAndBlendsOverWhatIsThere) {
  ImageRGBA im(16, 16);
  for (size_t i = 0; i < im.pixels.size(); ++i) im.pixels[i] = (i % 4 == 3) ? 1.0f : 0.5f;
  // Mostly outside the image: no crash, a few pixels drawn.
  ASSERT_EQ(drawTextFreeType(im, -30, 10, "WWWW", 24, Vec3f(0.0f), kFont), "");
  bool darker = false;
  for (size_t i = 0; i < im.pixels.size(); i += 4) {
    EXPECT_GE(im.pixels[i], 0.0f);
    EXPECT_LE(im.pixels[i], 0.5f);
    EXPECT_FLOAT_EQ(im.pixels[i + 3], 1.0f);
    darker |= im.pixels[i] < 0.5f;
  }
  EXPECT_TRUE(darker);
}

TEST(Text, FontsByNameAndErrors) {
  ImageRGBA im(64, 32);
  EXPECT_EQ(drawTextFreeType(im, 2, 20, "ok", 12, Vec3f(1.0f), "DejaVuSans"), "");
  EXPECT_GT(drawn(im).count, 5);
  EXPECT_NE(drawTextFreeType(im, 2, 20, "x", 12, Vec3f(1.0f), "/nonexistent/font.ttf")
                .find("/nonexistent/font.ttf"),
            std::string::npos);
  EXPECT_NE(drawTextFreeType(im, 2, 20, "x", 12, Vec3f(1.0f), "/etc/hostname"), "");
  EXPECT_NE(drawTextFreeType(im, 2, 20, "x", 0, Vec3f(1.0f), kFont), "");
  // Malformed UTF-8 is drawn as replacement glyphs, not read past the end.
  EXPECT_EQ(drawTextFreeType(im, 2, 20, std::string("a\xe2\x82", 3), 12, Vec3f(1.0f), kFont), "");
}

}  // namespace
}  // namespace illum
