// The executable's side of the imaging module (imaging_api.h): finds and loads
// libillum_imaging.so on first use, and the image and colour entry points that need it only
// for some inputs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "film/image.h"
#include "imaging/display_api.h"
#include "imaging/imaging_api.h"

namespace illum {

// The module's table; loaded (dlopen) on the first call, thread-safe. Throws
// std::runtime_error naming every path tried and the loader's reason when the module cannot be
// loaded or is from another build. Search order: <directory of the executable>/
// ILLUM_IMAGING_RELATIVE_PATH (the installed and the build-tree layout, e.g.
// bin/../lib/illum/libillum_imaging.so), then the module of the build tree this code was
// compiled in (test executables live elsewhere).
const ImagingApi& imagingModule();
// Whether imagingModule() has loaded the module in this process.
bool imagingModuleLoaded();
// The display module's table (display_api.h: PNG previews, the OCIO config, label text), loaded
// on first use like imagingModule(), from ILLUM_DISPLAY_RELATIVE_PATH beside the executable or
// this build tree.
const DisplayApi& displayModule();
// Candidate paths of the module, in search order.
std::vector<std::filesystem::path> imagingModulePaths();

// Reads an image: OpenEXR files through OpenEXR (film/exr_io.h, no module), anything else (and
// EXRs OpenEXR alone cannot map to RGBA, e.g. luminance-only) through the module. "" on
// success, else a message. `info` (optional) gets the channel count and pixel type.
std::string readImage(const std::filesystem::path& path, ImageRGBA& image,
                      ImageFileInfo* info = nullptr);

// film/preview.h writePreview through the module. "" on success, else a message.
std::string writePreviewImage(const std::filesystem::path& path, const ImageRGBA& image,
                              const PreviewRequest& request = {});

// Draws text through the module (ImagingApi::drawText) with the label font: $ILLUM_FONT, else
// DejaVu Sans (Debian's fonts-dejavu-core, which tools/install-deps.sh installs), else
// whatever OIIO finds under that name. "" on success, else a message.
std::string drawText(ImageRGBA& image, int x, int y, const std::string& text, int size,
                     const Vec3f& color);
// The font drawText uses.
std::string labelFont();

// The colour config a render names in its EXR metadata (illum/ocioConfig,
// illum/workingColorSpace): the same selection as color/ocio_config.h colorConfig(), read
// without OpenColorIO when the config file states its scene_linear colour space plainly
// (color/config_file.h), else through the module. Cached per process; throws
// std::runtime_error like colorConfig().
struct ColorConfigIdentity {
  std::string source;  // color/config_file.h colorConfigLabel: its name, or "$OCIO=<path> (name)"
  std::string workingSpace;  // the scene_linear role's colour space
};
const ColorConfigIdentity& colorConfigIdentity();

// "" when the colour config can be used, else why not: the identity above, and with
// `throughOcio` (a preview or display-referred output is coming) the config loaded by
// OpenColorIO itself, so that a broken $OCIO fails before the render, not after it.
std::string checkColorConfig(bool throughOcio);

}  // namespace illum
