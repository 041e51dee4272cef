// Multi-part EXR (OpenEXR 2): several RGBA images over one display window, each its own part
// with a name and a data window. The lookdev contact sheet writes the whole sheet as part 0
// and one part per cell (issue #10), so a compositor can take the cells apart.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "film/exr_io.h"
#include "film/image.h"

namespace illum {

struct ExrPart {
  std::string name;    // unique in the file
  PixelRegion window;  // where `image` lies in the display window (its size)
  ImageRGBA image;
  std::map<std::string, std::string> strings;  // this part's own string attributes
};

// Writes the parts (32-bit float RGBA, ZIP) atomically; `metadata` goes into every part's
// header (the first part's typed attributes too). "" on success, else a message.
std::string writeExrParts(const std::filesystem::path& path, const std::vector<ExrPart>& parts,
                          int displayWidth, int displayHeight, const ExrMetadata& metadata);

// Reads every part's name, data window, RGBA and string attributes.
std::string readExrParts(const std::filesystem::path& path, std::vector<ExrPart>& parts);

}  // namespace illum
