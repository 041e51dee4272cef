// PNG/JPEG previews through OpenColorIO's display/view transform (DESIGN.md §8), never by
// clamping linear values.
#pragma once

#include <filesystem>
#include <string>

#include "film/image.h"

namespace illum {

struct ColorConfig;

struct PreviewOptions {
  std::string display;  // empty = the config's default display
  std::string view;     // empty = the display's default view
  // Write alpha (straight, as PNG defines it: partially covered RGB is un-premultiplied before
  // the view transform). false = RGB only. Formats without alpha (JPEG) always get RGB.
  bool alpha = true;
  const ColorConfig* config = nullptr;  // nullptr = colorConfig(), the process-wide config
};

// Converts the scene-linear image through OCIO (colorConfig(), working space -> display/view),
// quantises to 8 bits with rounding and writes PNG, or JPEG etc. by the file extension, through
// OpenImageIO. Returns an empty string on success, else what failed (unknown display/view names
// come with the available ones). Written atomically like the EXR.
std::string writePreview(const std::filesystem::path& path, const ImageRGBA& image,
                         const PreviewOptions& options = {});

}  // namespace illum
