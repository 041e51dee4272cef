#include "film/png_file.h"

#include <fmt/format.h>
#include <png.h>

#include <exception>
#include <new>

#include "film/atomic_file.h"
#include "film/display_encode.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

// libpng's simplified API: its errors come back in image.message (nothing is printed).
std::string pngMessage(const png_image& image, const char* fallback) {
  return image.message[0] ? std::string(image.message) : std::string(fallback);
}

}  // namespace

std::string writePng8(const fs::path& path, int width, int height, int channels,
                      const std::vector<uint8_t>& bytes) {
  if (width <= 0 || height <= 0 || (channels != 3 && channels != 4) ||
      bytes.size() != size_t(width) * size_t(height) * size_t(channels))
    return "writePng8: bad image size";
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  // libpng's fast mode (no row filters, a lighter zlib level) writes a 512x606 lookdev sheet in
  // about 13 ms instead of 29 (measured in bench/README), and our rendered images come out
  // smaller, not larger: their noise defeats the filters. It counts towards --watch's 0.3 s
  // from a save to the new image.
  image.flags = PNG_IMAGE_FLAG_FAST;
  if (!png_image_write_to_file(&image, path.c_str(), 0, bytes.data(), 0, nullptr)) {
    std::string why = pngMessage(image, "libpng could not write it");
    png_image_free(&image);
    return why;
  }
  return {};
}

std::string readPng8(const fs::path& path, int channels, int* width, int* height,
                     std::vector<uint8_t>& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    return pngMessage(image, "not a readable PNG file");
  image.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  bytes.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, bytes.data(), 0, nullptr)) {
    std::string why = pngMessage(image, "the PNG data is damaged");
    png_image_free(&image);
    return why;
  }
  *width = int(image.width);
  *height = int(image.height);
  return {};
}

std::string writePngPreview(const fs::path& path, const ImageRGBA& image,
                            const PreviewOptions& options) {
  try {
    const int channels = options.alpha ? 4 : 3;
    std::vector<uint8_t> bytes;
    if (std::string e = displayEncode8(path.string(), image, options, channels, bytes); !e.empty())
      return e;
    return detail::writeAtomically(path, "preview", [&](const fs::path& tmp) -> std::string {
      if (std::string e = writePng8(tmp, image.width, image.height, channels, bytes); !e.empty())
        return e;
      // Read the whole file back before it may replace the target: a full disk can leave a
      // short file that a writer reported as written.
      int w = 0, h = 0;
      std::vector<uint8_t> back;
      if (!readPng8(tmp, channels, &w, &h, back).empty() || w != image.width || h != image.height ||
          back != bytes)
        return "the file written is incomplete or unreadable (disk full?)";
      return std::string();
    });
  } catch (const std::bad_alloc&) {
    return fmt::format("cannot write preview {}: not enough memory for a {}x{} preview",
                       path.string(), image.width, image.height);
  } catch (const std::exception& e) {
    return fmt::format("cannot write preview {}: {}", path.string(), e.what());
  }
}

}  // namespace illum
