#include "film/preview.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <vector>

#include "film/atomic_file.h"
#include "film/display_encode.h"
#include "film/png_file.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

std::string oiioError(const OIIO::ImageOutput* out) {
  std::string e = out ? out->geterror() : std::string();
  if (e.empty()) e = OIIO::geterror();
  return e.empty() ? "unknown OpenImageIO error" : e;
}

}  // namespace

namespace {
std::string writePreviewUnguarded(const fs::path& path, const ImageRGBA& image,
                                  const PreviewOptions& options);
}  // namespace

// Every failure is an output error with a message, an allocation that fails included (it was an
// exception that ended the render command with exit 3 and no context).
std::string writePreview(const fs::path& path, const ImageRGBA& image,
                         const PreviewOptions& options) {
  try {
    return writePreviewUnguarded(path, image, options);
  } catch (const std::bad_alloc&) {
    return fmt::format("cannot write preview {}: not enough memory for a {}x{} preview",
                       path.string(), image.width, image.height);
  } catch (const std::exception& e) {
    return fmt::format("cannot write preview {}: {}", path.string(), e.what());
  }
}

namespace {
std::string writePreviewUnguarded(const fs::path& path, const ImageRGBA& image,
                                  const PreviewOptions& options) {
  if (isPngPath(path)) return writePngPreview(path, image, options);  // libpng, no OIIO
  // Check the format before any work or directory creation (create() does not open the file).
  auto probe = OIIO::ImageOutput::create(path.string());
  if (!probe) {
    OIIO::geterror();  // clear OIIO's per-thread error
    return fmt::format("cannot write preview {}: no image writer for \"{}\" files", path.string(),
                       path.extension().string());
  }
  const int channels = options.alpha && probe->supports("alpha") ? 4 : 3;
  std::vector<uint8_t> bytes;
  if (std::string e = displayEncode8(path.string(), image, options, channels, bytes); !e.empty())
    return e;

  return detail::writeAtomically(path, "preview", [&](const fs::path& tmp) -> std::string {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out)
      return fmt::format("no image writer for \"{}\" files ({})", path.extension().string(),
                         oiioError(nullptr));
    OIIO::ImageSpec spec(image.width, image.height, channels, OIIO::TypeDesc::UINT8);
    if (channels == 4) {
      spec.alpha_channel = 3;
      spec.attribute("oiio:UnassociatedAlpha", 1);  // already straight: OIIO must not divide again
    }
    spec.attribute("Software", "illum");
    // Quality 95 for JPEG only: TIFF reads "jpeg:95" as lossy JPEG-in-TIFF (it did, until a
    // test compared a TIFF preview's bytes with the PNG's).
    if (std::string(out->format_name()) == "jpeg") spec.attribute("Compression", "jpeg:95");
    if (!out->open(tmp.string(), spec)) return oiioError(out.get());
    bool ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    std::string error = ok ? std::string() : oiioError(out.get());
    if (!out->close() && error.empty()) error = oiioError(out.get());
    if (!error.empty()) return error;
    // OIIO's writers can report success for a file the disk had no room for (the final flush's
    // error is dropped): read the whole file back before it may replace the target.
    auto in = OIIO::ImageInput::open(tmp.string());
    std::vector<uint8_t> back(bytes.size());
    if (!in || in->spec().width != image.width || in->spec().height != image.height ||
        in->spec().nchannels != channels ||
        !in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, back.data()))
      return "the file written is incomplete or unreadable (disk full?)";
    return std::string();
  });
}

}  // namespace

}  // namespace illum
