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
#include <fmt/format.h>

#include <exception>
#include <system_error>
#include <vector>

#include "film/atomic_file.h"

namespace fs = std::filesystem;

namespace illum {
namespace {

constexpr const char* kChannels[4] = {"R", "G", "B", "A"};

std::string writeExrFile(const fs::path& file, const ImageRGBA& image, const ExrMetadata& metadata,
                         const ExrWriteOptions& options) {
  const int w = image.width, h = image.height;
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;  // lossless: references for CI must be exact
  header.lineOrder() = Imf::INCREASING_Y;
  const Imf::PixelType type = options.half ? Imf::HALF : Imf::FLOAT;
  for (const char* c : kChannels) header.channels().insert(c, Imf::Channel(type));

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

  // Scanlines are 4 interleaved channels; half needs its own converted copy.
  std::vector<Imath::half> halves;
  const char* base = reinterpret_cast<const char*>(image.pixels.data());
  size_t elem = sizeof(float);
  if (options.half) {
    halves.assign(image.pixels.begin(), image.pixels.end());
    base = reinterpret_cast<const char*>(halves.data());
    elem = sizeof(Imath::half);
  }
  Imf::FrameBuffer fb;
  for (int c = 0; c < 4; ++c)
    fb.insert(kChannels[c],
              Imf::Slice(type, const_cast<char*>(base + c * elem), 4 * elem, 4 * elem * size_t(w)));
  {
    Imf::OutputFile out(file.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }  // the destructor writes the line-offset table and closes the file

  // ~OutputFile swallows errors from its final writes, so check the result is complete before
  // it may replace the target.
  Imf::InputFile check(file.c_str());
  if (!check.isComplete()) return "the written file is incomplete";
  return {};
}

}  // namespace

std::string writeExr(const fs::path& path, const ImageRGBA& image, const ExrMetadata& metadata,
                     const ExrWriteOptions& options) {
  if (image.width <= 0 || image.height <= 0)
    return fmt::format("cannot write EXR {}: image is empty ({}x{})", path.string(), image.width,
                       image.height);
  if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
    return fmt::format("cannot write EXR {}: pixel buffer holds {} floats, expected {}x{}x4",
                       path.string(), image.pixels.size(), image.width, image.height);
  return detail::writeAtomically(path, "EXR", [&](const fs::path& tmp) {
    return writeExrFile(tmp, image, metadata, options);
  });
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

}  // namespace illum
