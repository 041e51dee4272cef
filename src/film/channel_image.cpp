#include "film/channel_image.h"

#include <fmt/format.h>

#include <algorithm>

#include "film/exr_io.h"

namespace illum {

int ChannelImage::find(const std::string& name) const {
  for (size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return int(c);
  return -1;
}

void ChannelImage::addChannel(std::string name, std::vector<float> values) {
  names.push_back(std::move(name));
  planes.push_back(std::move(values));
}

ChannelImage channelImageFromRgba(const ImageRGBA& rgba, bool withAlpha) {
  ChannelImage out;
  out.width = rgba.width;
  out.height = rgba.height;
  const size_t n = out.pixels();
  const int count = withAlpha ? 4 : 3;
  for (int c = 0; c < count; ++c) {
    std::vector<float> plane(n);
    for (size_t i = 0; i < n; ++i) plane[i] = rgba.pixels[i * 4 + size_t(c)];
    out.addChannel(std::string(1, "RGBA"[c]), std::move(plane));
  }
  return out;
}

ChannelImage channelImageFromExr(const ExrContents& contents) {
  ChannelImage out = channelImageFromRgba(contents.rgba, contents.hasAlpha);
  out.samplesPerPixel = contents.samplesPerPixel;
  out.x0 = contents.dataWindow.x0;
  out.y0 = contents.dataWindow.y0;
  out.displayWidth = contents.displayWidth;
  out.displayHeight = contents.displayHeight;
  for (const auto& p : contents.planes) out.addChannel(p.name, p.values);
  return out;
}

ImageRGBA rgbaFromChannelImage(const ChannelImage& image) {
  ImageRGBA out(image.width, image.height);
  const size_t n = image.pixels();
  for (int c = 0; c < 4; ++c) {
    const int k = image.find(std::string(1, "RGBA"[c]));
    for (size_t i = 0; i < n; ++i)
      out.pixels[i * 4 + size_t(c)] = k >= 0 ? image.planes[size_t(k)][i] : (c == 3 ? 1.0f : 0.0f);
  }
  return out;
}

std::string dataWindowText(const ChannelImage& image) {
  return fmt::format("[{}, {}) x [{}, {})", image.x0, image.x0 + image.width, image.y0,
                     image.y0 + image.height);
}

std::string selectChannels(const ChannelImage& image, const std::vector<std::string>& names,
                           ChannelImage& out) {
  ChannelImage selected;
  selected.width = image.width;
  selected.height = image.height;
  selected.displayReferred = image.displayReferred;
  selected.samplesPerPixel = image.samplesPerPixel;
  selected.x0 = image.x0, selected.y0 = image.y0;
  selected.displayWidth = image.displayWidth, selected.displayHeight = image.displayHeight;
  std::string missing;
  for (const auto& name : names) {
    const int c = image.find(name);
    if (c < 0) {
      missing += (missing.empty() ? "" : ", ") + name;
      continue;
    }
    selected.addChannel(name, image.planes[size_t(c)]);
  }
  if (!missing.empty()) return missing;
  out = std::move(selected);
  return {};
}

std::vector<std::string> splitChannelList(const std::string& list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= list.size()) {
    size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    std::string name = list.substr(start, end - start);
    const auto notSpace = [](unsigned char ch) { return !std::isspace(ch); };
    name.erase(name.begin(), std::find_if(name.begin(), name.end(), notSpace));
    name.erase(std::find_if(name.rbegin(), name.rend(), notSpace).base(), name.end());
    if (!name.empty()) out.push_back(name);
    start = end + 1;
  }
  return out;
}

std::string channelLayer(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? std::string() : name.substr(0, dot);
}

}  // namespace illum
