// The display side of a preview (DESIGN.md §8), without any image-file library: scene-linear
// RGBA through OCIO's display/view transform, then 8-bit quantisation. Shared by the PNG writer
// (film/png_file.h, in the light display module) and the OpenImageIO writer of other formats
// (film/preview.h, in the imaging module), so every format gets the same bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "film/image.h"
#include "film/preview.h"

namespace illum {

// Checks the image, display-encodes a copy (alpha: un-premultiplied first, as PNG stores
// straight alpha) and quantises it to `channels` bytes per pixel (3, or 4 with alpha).
// "" on success, else a message naming `path`.
// A display-encoded value in [0, 1] as a byte: std::lround(v * 255), clamped (NaN: 0).
// Inline, as x + 0.5 is exact in double for x below 255: its floor rounds halves away from
// zero as lround does (a libm call per channel otherwise).
inline uint8_t quantize8(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= 1.0f) return 255;
  return uint8_t(int(double(v * 255.0f) + 0.5));
}

std::string displayEncode8(const std::string& path, const ImageRGBA& image,
                           const PreviewOptions& options, int channels,
                           std::vector<uint8_t>& bytes);

}  // namespace illum
