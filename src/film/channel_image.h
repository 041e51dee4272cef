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
  // Where the pixels lie in the image: an EXR's data window origin (a crop or tile of illum's
  // starts at its region's corner), 0 for other formats. Pixel (x, y) of the planes is image
  // pixel (x0 + x, y0 + y), and every coordinate `illum compare` reports is the latter.
  int x0 = 0, y0 = 0;
  // The display window's size when the file has one (an EXR), else 0: only where a --diff EXR
  // puts its data window.
  int displayWidth = 0, displayHeight = 0;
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

// The data window, "[x0, x1) x [y0, y1)" (exr_io's notation for regions).
std::string dataWindowText(const ChannelImage& image);
// Both images cover the same pixels of the image: same data window origin and size.
inline bool sameDataWindow(const ChannelImage& a, const ChannelImage& b) {
  return a.x0 == b.x0 && a.y0 == b.y0 && a.width == b.width && a.height == b.height;
}

// The channels of `image` named in `names`, in that order. Returns "" or which names are
// missing.
std::string selectChannels(const ChannelImage& image, const std::vector<std::string>& names,
                           ChannelImage& out);
// "R,G,B" -> {"R", "G", "B"} (spaces around names are dropped, empty names are skipped).
std::vector<std::string> splitChannelList(const std::string& list);

// The layer of a channel name: the part before the last '.', "" for R, G, B, A, Z, ...
std::string channelLayer(const std::string& name);

}  // namespace illum
