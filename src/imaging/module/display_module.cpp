// The display module (src/imaging/display_api.h): PNG previews, the OCIO config and label text
// on OpenColorIO, libpng and FreeType. Built as libillum_display.so; the only exported symbol is
// illum_display_module (see display_module.map).
#include <exception>

#include "color/ocio_config.h"
#include "film/png_file.h"
#include "film/text.h"
#include "imaging/display_api.h"

namespace illum {
namespace {

std::string writePngPreviewFile(const std::filesystem::path& path, const ImageRGBA& image,
                                const PreviewRequest& request) {
  return writePngPreview(path, image, previewOptions(request));
}

std::string colorConfigIdentity(std::string* source, std::string* workingSpace) {
  try {
    const ColorConfig& cfg = colorConfig();
    *source = cfg.source;
    *workingSpace = cfg.workingSpace;
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string drawText(ImageRGBA& image, int x, int y, const std::string& text, int size,
                     const Vec3f& color, const std::string& font) {
  try {
    return drawTextFreeType(image, x, y, text, size, color, font);
  } catch (const std::exception& e) {
    return std::string("cannot draw text: ") + e.what();
  }
}

const DisplayApi kApi = {
    kDisplayAbiVersion, displayFingerprint(), writePngPreviewFile, colorConfigIdentity, drawText,
};

}  // namespace
}  // namespace illum

// The module's one export: the table, if the caller was built with the same ABI and layouts.
extern "C" __attribute__((visibility("default"))) const illum::DisplayApi* illum_display_module(
    uint32_t abiVersion, uint64_t fingerprint) {
  if (abiVersion != illum::kDisplayAbiVersion || fingerprint != illum::displayFingerprint())
    return nullptr;
  return &illum::kApi;
}
