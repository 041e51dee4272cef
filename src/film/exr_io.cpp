#include "film/exr_io.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>
#include <ImfThreading.h>
#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

#include "film/atomic_file.h"

namespace fs = std::filesystem;

namespace illum {

// OpenEXR's worker threads, started on the first write of a large image (its pool is empty by
// default, and a file's thread count only says how many of them it may use). Small images are
// compressed on the calling thread: starting the pool costs more than it saves there (about
// 1 ms of a 16x16 render's 25).
int exrThreadCount(size_t pixels) {
  if (pixels < 65536) return 0;
  static const int n = [] {
    const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
    Imf::setGlobalThreadCount(threads);
    return threads;
  }();
  return n;
}

namespace {

constexpr const char* kChannels[4] = {"R", "G", "B", "A"};

std::string writeExrFile(const fs::path& file, const ImageRGBA& image,
                         const std::vector<FilmImage::Plane>& planes, const PixelRegion& window,
                         int fullWidth, int fullHeight, const ExrMetadata& metadata,
                         const ExrWriteOptions& options) {
  const int w = image.width, h = image.height;
  const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(fullWidth - 1, fullHeight - 1));
  const Imath::Box2i data(Imath::V2i(window.x0, window.y0),
                          Imath::V2i(window.x0 + w - 1, window.y0 + h - 1));
  Imf::Header header(display, data);
  // Lossless either way: references for CI must be exact.
  header.compression() = options.uncompressed ? Imf::NO_COMPRESSION : Imf::ZIP_COMPRESSION;
  header.zipCompressionLevel() = kExrZipLevel;
  header.lineOrder() = Imf::INCREASING_Y;
  const Imf::PixelType type = options.half ? Imf::HALF : Imf::FLOAT;
  for (const char* c : kChannels) header.channels().insert(c, Imf::Channel(type));
  // Data layers stay 32-bit float (depth and ids must be exact) and are never colour managed.
  for (const auto& p : planes) {
    if (p.values.size() != size_t(w) * size_t(h))
      return fmt::format("channel {} holds {} values, expected {}x{}", p.name, p.values.size(), w,
                         h);
    if (header.channels().findChannel(p.name)) return "duplicate channel " + p.name;
    header.channels().insert(p.name, Imf::Channel(Imf::FLOAT));
  }

  // Typed attributes first (pbrt-v4 names), so a string key cannot silently take their place.
  if (metadata.renderTimeSeconds > 0)
    header.insert("renderTimeSeconds", Imf::FloatAttribute(metadata.renderTimeSeconds));
  if (metadata.samplesPerPixel > 0)
    header.insert("samplesPerPixel", Imf::IntAttribute(metadata.samplesPerPixel));
  if (metadata.writeChromaticities)
    Imf::addChromaticities(header, Imf::Chromaticities());  // default = Rec.709 primaries, D65
  for (const auto& [key, value] : metadata.strings) {
    if (key.empty()) return "metadata has an empty attribute name";
    if (header.find(key) != header.end())
      return fmt::format("metadata key \"{}\" clashes with a header attribute illum writes", key);
    header.insert(key, Imf::StringAttribute(value));
  }

  // Scanlines are 4 interleaved channels; half needs its own converted copy. Slices are
  // addressed in data-window coordinates (OpenEXR subtracts nothing for us).
  std::vector<Imath::half> halves;
  const char* base = reinterpret_cast<const char*>(image.pixels.data());
  size_t elem = sizeof(float);
  if (options.half) {
    halves.assign(image.pixels.begin(), image.pixels.end());
    base = reinterpret_cast<const char*>(halves.data());
    elem = sizeof(Imath::half);
  }
  const ptrdiff_t origin = ptrdiff_t(window.y0) * ptrdiff_t(w) + ptrdiff_t(window.x0);
  Imf::FrameBuffer fb;
  for (int c = 0; c < 4; ++c)
    fb.insert(kChannels[c], Imf::Slice(type, const_cast<char*>(base + c * elem - origin * 4 * elem),
                                       4 * elem, 4 * elem * size_t(w)));
  for (const auto& p : planes)
    fb.insert(p.name, Imf::Slice(Imf::FLOAT,
                                 const_cast<char*>(reinterpret_cast<const char*>(p.values.data()) -
                                                   origin * ptrdiff_t(sizeof(float))),
                                 sizeof(float), sizeof(float) * size_t(w)));
  {
    Imf::OutputFile out(file.c_str(), header, exrThreadCount(size_t(w) * size_t(h)));
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }  // the destructor writes the line-offset table and closes the file

  // ~OutputFile swallows errors from its final writes, so check the result is complete before
  // it may replace the target.
  Imf::InputFile check(file.c_str());
  if (!check.isComplete()) return "the written file is incomplete";
  return {};
}

std::string checkImage(const fs::path& path, const ImageRGBA& image) {
  if (image.width <= 0 || image.height <= 0)
    return fmt::format("cannot write EXR {}: image is empty ({}x{})", path.string(), image.width,
                       image.height);
  if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
    return fmt::format("cannot write EXR {}: pixel buffer holds {} floats, expected {}x{}x4",
                       path.string(), image.pixels.size(), image.width, image.height);
  return {};
}

}  // namespace

std::string writeExr(const fs::path& path, const ImageRGBA& image, const ExrMetadata& metadata,
                     const ExrWriteOptions& options) {
  if (std::string err = checkImage(path, image); !err.empty()) return err;
  return detail::writeAtomically(path, "EXR", [&](const fs::path& tmp) {
    return writeExrFile(tmp, image, {}, PixelRegion{0, 0, image.width, image.height}, image.width,
                        image.height, metadata, options);
  });
}

std::string writeExr(const fs::path& path, const FilmImage& image, int fullWidth, int fullHeight,
                     const ExrMetadata& metadata, const ExrWriteOptions& options) {
  if (std::string err = checkImage(path, image.rgba); !err.empty()) return err;
  const PixelRegion& r = image.region;
  if (r.width() != image.rgba.width || r.height() != image.rgba.height || r.x0 < 0 || r.y0 < 0 ||
      r.x1 > fullWidth || r.y1 > fullHeight)
    return fmt::format("cannot write EXR {}: region [{}, {}) x [{}, {}) is not inside {}x{}",
                       path.string(), r.x0, r.x1, r.y0, r.y1, fullWidth, fullHeight);
  return detail::writeAtomically(path, "EXR", [&](const fs::path& tmp) {
    return writeExrFile(tmp, image.rgba, image.planes, r, fullWidth, fullHeight, metadata, options);
  });
}

std::string readExrContents(const fs::path& path, ExrContents& out) {
  if (std::string err = readExr(path, out.rgba, &out.metadata); !err.empty()) return err;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow(), disp = header.displayWindow();
    out.dataWindow = {dw.min.x, dw.min.y, dw.max.x + 1, dw.max.y + 1};
    out.displayWidth = disp.max.x - disp.min.x + 1;
    out.displayHeight = disp.max.y - disp.min.y + 1;
    const size_t w = size_t(out.rgba.width), h = size_t(out.rgba.height);
    out.planes.clear();
    const Imf::ChannelList& channels = header.channels();
    out.hasAlpha = channels.findChannel("A") != nullptr;
    out.samplesPerPixel = 0;
    if (auto* spp = header.findTypedAttribute<Imf::IntAttribute>("samplesPerPixel"))
      out.samplesPerPixel = spp->value();
    for (auto it = channels.begin(); it != channels.end(); ++it) {
      const std::string name = it.name();
      if (name == "R" || name == "G" || name == "B" || name == "A") continue;
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1) continue;
      out.planes.push_back({name, std::vector<float>(w * h, 0.0f)});
    }
    Imf::FrameBuffer fb;
    for (auto& p : out.planes)
      fb.insert(p.name, Imf::Slice::Make(Imf::FLOAT, p.values.data(), dw, sizeof(float),
                                         sizeof(float) * w));
    if (!out.planes.empty()) {
      file.setFrameBuffer(fb);
      file.readPixels(dw.min.y, dw.max.y);
    }
  } catch (const std::exception& e) {
    return fmt::format("cannot read EXR {}: {}", path.string(), e.what());
  }
  return {};
}

std::string readExr(const fs::path& path, ImageRGBA& image,
                    std::map<std::string, std::string>* metadata) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fmt::format("cannot read EXR {}: no such file", path.string());
  if (!fs::is_regular_file(path, ec))
    return fmt::format("cannot read EXR {}: not a regular file", path.string());
  if (!Imf::isOpenExrFile(path.c_str()))
    return fmt::format("cannot read EXR {}: not an OpenEXR file", path.string());
  try {
    Imf::InputFile file(path.c_str());  // part 0 of a multi-part file
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1;
    const long long h = (long long)dw.max.y - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > (1 << 30) / h)
      return fmt::format("cannot read EXR {}: unusable data window {}x{}", path.string(), w, h);

    const Imf::ChannelList& channels = header.channels();
    for (int c = 0; c < 3; ++c) {
      const Imf::Channel* ch = channels.findChannel(kChannels[c]);
      if (!ch) {
        std::string names;
        for (auto it = channels.begin(); it != channels.end(); ++it)
          names += fmt::format("{}{}", names.empty() ? "" : ", ", it.name());
        return fmt::format("cannot read EXR {}: no R, G, B channels in the first part (has: {})",
                           path.string(), names.empty() ? "none" : names);
      }
      if (ch->xSampling != 1 || ch->ySampling != 1)
        return fmt::format("cannot read EXR {}: subsampled channel {} is not supported",
                           path.string(), kChannels[c]);
    }

    ImageRGBA result(static_cast<int>(w), static_cast<int>(h));
    Imf::FrameBuffer fb;
    for (int c = 0; c < 4; ++c)  // a missing A is filled with 1 (fully covered)
      fb.insert(kChannels[c],
                Imf::Slice::Make(Imf::FLOAT, result.pixels.data() + c, dw, 4 * sizeof(float),
                                 4 * sizeof(float) * size_t(w), 1, 1, c == 3 ? 1.0 : 0.0));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);

    if (metadata) {
      metadata->clear();
      for (auto it = header.begin(); it != header.end(); ++it)
        if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
          (*metadata)[it.name()] = s->value();
    }
    image = std::move(result);
  } catch (const std::exception& e) {
    return fmt::format("cannot read EXR {}: {}", path.string(), e.what());
  }
  return {};
}

std::string readExrMetadata(const fs::path& path, std::map<std::string, std::string>& metadata) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return fmt::format("cannot read EXR {}: no such file", path.string());
  if (!Imf::isOpenExrFile(path.c_str()))
    return fmt::format("cannot read EXR {}: not an OpenEXR file", path.string());
  try {
    Imf::InputFile file(path.c_str());
    metadata.clear();
    for (auto it = file.header().begin(); it != file.header().end(); ++it)
      if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        metadata[it.name()] = s->value();
  } catch (const std::exception& e) {
    return fmt::format("cannot read EXR {}: {}", path.string(), e.what());
  }
  return {};
}

}  // namespace illum
