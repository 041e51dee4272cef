// PNG/JPEG previews through OpenColorIO's display/view transform (DESIGN.md §8), never by
// clamping linear values.
#pragma once

#include <filesystem>
#include <string>

#include "film/image.h"

namespace illum {

struct PreviewOptions {
  std::string display;  // empty = the config's default display
  std::string view;     // empty = the display's default view
};

// Returns an empty string on success, else what failed. Written atomically like the EXR.
std::string writePreview(const std::filesystem::path& path, const ImageRGBA& image,
                         const PreviewOptions& options = {});

}  // namespace illum
