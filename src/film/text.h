// Text into an image with FreeType (lookdev's contact-sheet labels), in the display module
// (src/imaging/display_api.h): no OpenImageIO.
#pragma once

#include <string>

#include "core/math.h"
#include "film/image.h"

namespace illum {

// Draws UTF-8 `text` with the TrueType/OpenType font file `fontFile`, `size` pixels per em,
// the left end of its baseline at (x, y). Each glyph pixel blends `color` over the image by the
// glyph's coverage (RGB) and raises alpha towards 1 by it. "" on success, else a message (the
// font cannot be opened, a bad size).
std::string drawTextFreeType(ImageRGBA& image, int x, int y, const std::string& text, int size,
                             const Vec3f& color, const std::string& fontFile);

}  // namespace illum
