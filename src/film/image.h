// A float RGBA image in scene-linear working space (Rec.709 primaries, D65), row 0 at the top.
#pragma once

#include <cstddef>
#include <vector>

namespace illum {

struct ImageRGBA {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // width * height * 4, RGBA, A = coverage

  ImageRGBA() = default;
  ImageRGBA(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h) * 4, 0.0f) {}
  float* at(int x, int y) { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * 4]; }
  const float* at(int x, int y) const {
    return &pixels[(size_t(y) * size_t(width) + size_t(x)) * 4];
  }
};

}  // namespace illum
