// The boundary between the executable and its display module, libillum_display.so (issue #10,
// the first look): PNG previews, the OCIO config and text, built on OpenColorIO, libpng and
// FreeType, which load in about 10 ms. OpenImageIO's module (imaging_api.h) loads in 0.25-0.3 s
// (the symbol binding of its ~260 libraries), which had been on the path of every preview and
// of lookdev's first pass; it is now loaded only for textures, non-EXR images and preview
// formats other than PNG. Same rules as imaging_api.h: one exported C symbol returning a table
// checked against the caller's ABI version and layout fingerprint.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/math.h"
#include "film/image.h"
#include "imaging/imaging_api.h"

namespace illum {

inline constexpr uint32_t kDisplayAbiVersion = 1;
inline constexpr const char* kDisplayEntryPoint = "illum_display_module";

struct DisplayApi {
  uint32_t abiVersion;
  uint64_t fingerprint;  // displayFingerprint() of the module's build
  // film/png_file.h writePngPreview with the process-wide OCIO config.
  std::string (*writePngPreview)(const std::filesystem::path&, const ImageRGBA&,
                                 const PreviewRequest&);
  // The process-wide OCIO config (color/ocio_config.h colorConfig()). "" on success.
  std::string (*colorConfigIdentity)(std::string* source, std::string* workingSpace);
  // film/text.h drawTextFreeType: `font` is a font file or a name searched in the font folders.
  std::string (*drawText)(ImageRGBA& image, int x, int y, const std::string& text, int size,
                          const Vec3f& color, const std::string& font);
};

constexpr uint64_t displayFingerprint() {
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint64_t v :
       {uint64_t(kDisplayAbiVersion), uint64_t(sizeof(DisplayApi)), uint64_t(sizeof(ImageRGBA)),
        uint64_t(sizeof(PreviewRequest)), uint64_t(sizeof(std::string)), uint64_t(sizeof(Vec3f))})
    h = (h ^ v) * 0x100000001b3ull;
  return h;
}

using DisplayEntryFunction = const DisplayApi* (*)(uint32_t abiVersion, uint64_t fingerprint);

}  // namespace illum
