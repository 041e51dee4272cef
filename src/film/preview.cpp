#include "film/preview.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <exception>
#include <vector>

#include "color/ocio_config.h"
#include "film/atomic_file.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

uint8_t quantize8(float v) {
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= 1.0f) return 255;
  return uint8_t(std::lround(v * 255.0f));
}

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
  if (image.width <= 0 || image.height <= 0)
    return fmt::format("cannot write preview {}: image is empty ({}x{})", path.string(),
                       image.width, image.height);
  if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
    return fmt::format("cannot write preview {}: pixel buffer size does not match {}x{}",
                       path.string(), image.width, image.height);

  // Check the format before any work or directory creation (create() does not open the file).
  if (!OIIO::ImageOutput::create(path.string())) {
    OIIO::geterror();  // clear OIIO's per-thread error
    return fmt::format("cannot write preview {}: no image writer for \"{}\" files", path.string(),
                       path.extension().string());
  }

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
    const size_t width = size_t(image.width);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, size_t(image.height), 16),
                      [&](const tbb::blocked_range<size_t>& rows) {
                        proc.apply(rgba.data() + rows.begin() * width * 4, rows.size() * width, 4);
                      });
  } catch (const std::exception& e) {
    return fmt::format("cannot write preview {}: {}", path.string(), e.what());
  }

  return detail::writeAtomically(path, "preview", [&](const fs::path& tmp) -> std::string {
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out)
      return fmt::format("no image writer for \"{}\" files ({})", path.extension().string(),
                         oiioError(nullptr));
    const int channels = options.alpha && out->supports("alpha") ? 4 : 3;
    std::vector<uint8_t> bytes(size_t(image.width) * size_t(image.height) * size_t(channels));
    for (size_t p = 0, n = size_t(image.width) * size_t(image.height); p < n; ++p)
      for (int c = 0; c < channels; ++c) bytes[p * channels + c] = quantize8(rgba[p * 4 + c]);

    OIIO::ImageSpec spec(image.width, image.height, channels, OIIO::TypeDesc::UINT8);
    if (channels == 4) {
      spec.alpha_channel = 3;
      spec.attribute("oiio:UnassociatedAlpha", 1);  // already straight: OIIO must not divide again
    }
    spec.attribute("Software", "illum");
    spec.attribute("Compression", "jpeg:95");  // ignored by formats other than JPEG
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
