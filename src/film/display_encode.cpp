#include "film/display_encode.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <exception>

#include "color/ocio_config.h"

namespace illum {

std::string displayEncode8(const std::string& path, const ImageRGBA& image,
                           const PreviewOptions& options, int channels,
                           std::vector<uint8_t>& bytes) {
  if (image.width <= 0 || image.height <= 0)
    return fmt::format("cannot write preview {}: image is empty ({}x{})", path, image.width,
                       image.height);
  if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
    return fmt::format("cannot write preview {}: pixel buffer size does not match {}x{}", path,
                       image.width, image.height);
  // Display-encode a copy: scene linear -> OCIO display/view (never a plain clamp of linear).
  std::vector<float> rgba = image.pixels;
  try {
    const ColorConfig& cfg = options.config ? *options.config : colorConfig();
    ColorProcessor proc = getDisplayProcessor(cfg, cfg.workingSpace, options.display, options.view);
    if (options.alpha) {
      // Our RGB is associated with alpha (EXR convention) but PNG stores straight alpha: undo
      // the premultiplication for partial coverage, before the non-linear encoding.
      for (size_t i = 0; i < rgba.size(); i += 4) {
        float a = rgba[i + 3];
        if (a > 0.0f && a < 1.0f)
          for (int c = 0; c < 3; ++c) rgba[i + c] /= a;
      }
    }
    // In row blocks on all threads (OCIO's CPU processors are safe to share): the transform is
    // per pixel, so the bytes are the same.
    // Then quantized, in the same blocks.
    const size_t width = size_t(image.width);
    bytes.resize(size_t(image.width) * size_t(image.height) * size_t(channels));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, size_t(image.height), 16),
                      [&](const tbb::blocked_range<size_t>& rows) {
                        proc.apply(rgba.data() + rows.begin() * width * 4, rows.size() * width, 4);
                        for (size_t p = rows.begin() * width; p < rows.end() * width; ++p)
                          for (int c = 0; c < channels; ++c)
                            bytes[p * size_t(channels) + size_t(c)] =
                                quantize8(rgba[p * 4 + size_t(c)]);
                      });
  } catch (const std::exception& e) {
    return fmt::format("cannot write preview {}: {}", path, e.what());
  }
  return {};
}

}  // namespace illum
