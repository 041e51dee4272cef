#include "film/exr_parts.h"

#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <fmt/format.h>

#include <set>

#include "film/atomic_file.h"
#include "film/exr_io.h"

namespace illum {

namespace {

constexpr const char* kChannels[4] = {"R", "G", "B", "A"};

Imf::FrameBuffer frameBuffer(const ImageRGBA& image, const PixelRegion& window) {
  const ptrdiff_t origin = ptrdiff_t(window.y0) * ptrdiff_t(image.width) + ptrdiff_t(window.x0);
  const char* base = reinterpret_cast<const char*>(image.pixels.data());
  Imf::FrameBuffer fb;
  for (int c = 0; c < 4; ++c)
    fb.insert(kChannels[c], Imf::Slice(Imf::FLOAT,
                                       const_cast<char*>(base + ptrdiff_t(c * sizeof(float)) -
                                                         origin * ptrdiff_t(4 * sizeof(float))),
                                       4 * sizeof(float), 4 * sizeof(float) * size_t(image.width)));
  return fb;
}

}  // namespace

std::string writeExrParts(const std::filesystem::path& path, const std::vector<ExrPart>& parts,
                          int displayWidth, int displayHeight, const ExrMetadata& metadata) {
  if (parts.empty()) return fmt::format("cannot write EXR {}: no parts", path.string());
  std::set<std::string> names;
  for (const ExrPart& p : parts) {
    if (p.name.empty() || !names.insert(p.name).second)
      return fmt::format("cannot write EXR {}: part name '{}' is empty or repeated", path.string(),
                         p.name);
    const PixelRegion& w = p.window;
    if (w.empty() || w.width() != p.image.width || w.height() != p.image.height || w.x0 < 0 ||
        w.y0 < 0 || w.x1 > displayWidth || w.y1 > displayHeight)
      return fmt::format("cannot write EXR {}: part '{}' does not fit its window", path.string(),
                         p.name);
  }
  return detail::writeAtomically(path, "EXR", [&](const std::filesystem::path& tmp) -> std::string {
    const Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(displayWidth - 1, displayHeight - 1));
    std::vector<Imf::Header> headers;
    for (size_t i = 0; i < parts.size(); ++i) {
      const PixelRegion& w = parts[i].window;
      Imf::Header h(display, Imath::Box2i(Imath::V2i(w.x0, w.y0), Imath::V2i(w.x1 - 1, w.y1 - 1)));
      h.compression() = Imf::ZIP_COMPRESSION;
      h.zipCompressionLevel() = kExrZipLevel;
      h.lineOrder() = Imf::INCREASING_Y;
      h.setName(parts[i].name);
      h.setType(Imf::SCANLINEIMAGE);
      for (const char* c : kChannels) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
      if (metadata.renderTimeSeconds > 0)
        h.insert("renderTimeSeconds", Imf::FloatAttribute(metadata.renderTimeSeconds));
      if (metadata.samplesPerPixel > 0)
        h.insert("samplesPerPixel", Imf::IntAttribute(metadata.samplesPerPixel));
      if (metadata.writeChromaticities) Imf::addChromaticities(h, Imf::Chromaticities());
      for (const auto* strings : {&metadata.strings, &parts[i].strings})
        for (const auto& [key, value] : *strings) {
          if (key.empty() || h.find(key) != h.end())
            return fmt::format("metadata key \"{}\" is empty or clashes", key);
          h.insert(key, Imf::StringAttribute(value));
        }
      headers.push_back(std::move(h));
    }
    {
      size_t pixels = 0;
      for (const auto& p : parts) pixels += size_t(p.window.width()) * size_t(p.window.height());
      Imf::MultiPartOutputFile out(tmp.c_str(), headers.data(), int(headers.size()), false,
                                   exrThreadCount(pixels));
      for (size_t i = 0; i < parts.size(); ++i) {
        Imf::OutputPart part(out, int(i));
        part.setFrameBuffer(frameBuffer(parts[i].image, parts[i].window));
        part.writePixels(parts[i].window.height());
      }
    }
    Imf::MultiPartInputFile check(tmp.c_str());
    for (int i = 0; i < check.parts(); ++i)
      if (!check.partComplete(i)) return "the written file is incomplete";
    return {};
  });
}

std::string readExrParts(const std::filesystem::path& path, std::vector<ExrPart>& parts) {
  try {
    Imf::MultiPartInputFile file(path.c_str());
    parts.clear();
    for (int i = 0; i < file.parts(); ++i) {
      const Imf::Header& h = file.header(i);
      const Imath::Box2i dw = h.dataWindow();
      ExrPart p;
      p.name = h.hasName() ? h.name() : fmt::format("part{}", i);
      p.window = {dw.min.x, dw.min.y, dw.max.x + 1, dw.max.y + 1};
      p.image = ImageRGBA(p.window.width(), p.window.height());
      for (auto it = h.begin(); it != h.end(); ++it)
        if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
          p.strings[it.name()] = s->value();
      Imf::InputPart part(file, i);
      Imf::FrameBuffer fb = frameBuffer(p.image, p.window);
      // A missing A reads as 1.
      fb["A"].fillValue = 1.0;
      part.setFrameBuffer(fb);
      part.readPixels(dw.min.y, dw.max.y);
      parts.push_back(std::move(p));
    }
    return {};
  } catch (const std::exception& e) {
    return fmt::format("cannot read EXR {}: {}", path.string(), e.what());
  }
}

}  // namespace illum
