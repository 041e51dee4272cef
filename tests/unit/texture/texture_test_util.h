// Test helpers: small images written with OIIO (and the shared temporary directory).
#pragma once

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "temp_dir.h"

namespace illum::testing {

// pixel(x, yFromTop, channel) -> value (0..255 for uint8, anything for float).
inline void writeImage(const std::string& path, int w, int h, int nc, OIIO::TypeDesc type,
                       const std::function<float(int, int, int)>& pixel,
                       std::vector<std::string> names = {}) {
  OIIO::ImageSpec spec(w, h, nc, type);
  if (!names.empty()) spec.channelnames = names;
  spec.attribute("oiio:UnassociatedAlpha", 1);  // write the values as given (no un-premultiply)
  std::vector<float> px(size_t(w) * h * nc);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nc; ++c) {
        float v = pixel(x, y, c);
        px[(size_t(y) * w + x) * nc + c] = type == OIIO::TypeDesc::UINT8 ? v / 255.0f : v;
      }
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(path, spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

inline void writeGrey8(const std::string& path, int value, int nc = 3, int size = 16) {
  writeImage(path, size, size, nc, OIIO::TypeDesc::UINT8,
             [&](int, int, int) { return float(value); });
}

// 64x64: lower-left red, lower-right green, upper-left blue, upper-right white (lower = bottom
// rows, v < 0.5), like tools/make_textures.py.
inline void writeQuadrants(const std::string& path) {
  writeImage(path, 64, 64, 3, OIIO::TypeDesc::UINT8, [](int x, int y, int c) {
    bool lower = y >= 32, right = x >= 32;
    int rgb[3];
    if (lower && !right)
      rgb[0] = 255, rgb[1] = 0, rgb[2] = 0;
    else if (lower && right)
      rgb[0] = 0, rgb[1] = 255, rgb[2] = 0;
    else if (!right)
      rgb[0] = 0, rgb[1] = 0, rgb[2] = 255;
    else
      rgb[0] = rgb[1] = rgb[2] = 255;
    return float(rgb[c]);
  });
}

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f << bytes;
}

}  // namespace illum::testing
