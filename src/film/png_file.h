// PNG previews with libpng alone (no OpenImageIO): the display module's writer
// (src/imaging/display_api.h), so a preview or a lookdev sheet costs a load of OCIO, libpng and
// FreeType (about 10 ms), not of OpenImageIO's ~260 libraries (0.25-0.3 s; issue #10's first
// pass).
#pragma once

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "film/image.h"
#include "film/preview.h"

namespace illum {

// writePreview (film/preview.h) for a .png path: OCIO's display/view transform, 8 bits, RGB or
// straight RGBA, written atomically and read back in full before it replaces `path`.
std::string writePngPreview(const std::filesystem::path& path, const ImageRGBA& image,
                            const PreviewOptions& options = {});

// 8-bit RGB (channels 3) or RGBA (4) bytes, rows top to bottom, to a PNG file (not atomic); ""
// or a message.
std::string writePng8(const std::filesystem::path& path, int width, int height, int channels,
                      const std::vector<uint8_t>& bytes);
// Reads an 8-bit PNG as `channels` bytes per pixel; "" or a message.
std::string readPng8(const std::filesystem::path& path, int channels, int* width, int* height,
                     std::vector<uint8_t>& bytes);

// Whether `path` names a PNG file by its extension (any case). Inline: the executable routes
// previews by it without linking libpng.
inline bool isPngPath(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

}  // namespace illum
