// An image with any set of named float channels ("R", "G", "B", "A", "albedo.R", "variance.G",
// "Z", ...), stored one plane per channel: what `illum compare` compares, so that every channel
// of every layer of an EXR takes part, not only RGBA (ux-conventions.md §2).
#pragma once

#include <string>
#include <vector>

#include "film/image.h"

namespace illum {

struct ExrContents;

struct ChannelImage {
  int width = 0, height = 0;
  std::vector<std::string> names;          // channel names, in file order (R, G, B, A first)
  std::vector<std::vector<float>> planes;  // planes[c][y * width + x]
  // Display-referred (a PNG/JPEG read as stored: sRGB-encoded values in [0, 1]) rather than
  // scene-linear (EXR). Decides LDR- against HDR-FLIP.
  bool displayReferred = false;
  int samplesPerPixel = 0;  // from the EXR header when known, else 0

  size_t pixels() const { return size_t(width) * size_t(height); }
  int channels() const { return int(names.size()); }
  // Index of the channel called `name`, or -1.
  int find(const std::string& name) const;
  const float* plane(int c) const { return planes[size_t(c)].data(); }
  void addChannel(std::string name, std::vector<float> values);
};

// R, G, B, then A when `withAlpha`.
ChannelImage channelImageFromRgba(const ImageRGBA& rgba, bool withAlpha = true);
// R, G, B, A (when the file had A) and every other channel of the EXR's first part.
ChannelImage channelImageFromExr(const ExrContents& contents);
// RGBA back again (missing R/G/B are 0, a missing A is 1).
ImageRGBA rgbaFromChannelImage(const ChannelImage& image);

// The channels of `image` named in `names`, in that order. Returns "" or which names are
// missing.
std::string selectChannels(const ChannelImage& image, const std::vector<std::string>& names,
                           ChannelImage& out);
// "R,G,B" -> {"R", "G", "B"} (spaces around names are dropped, empty names are skipped).
std::vector<std::string> splitChannelList(const std::string& list);

// The layer of a channel name: the part before the last '.', "" for R, G, B, A, Z, ...
std::string channelLayer(const std::string& name);

}  // namespace illum
