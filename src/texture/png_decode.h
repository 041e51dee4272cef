// A texture's PNG decoded by libpng directly, for the .tx conversion (texture_cache.cpp): one
// pass over the file where OpenImageIO's reader needs the damage check's full inflate first
// (image_check.h: libpng's default handlers print its errors to stderr, ours only record them).
// The common layouts only; anything else is left to OpenImageIO.
#pragma once

#include <filesystem>
#include <vector>

namespace illum {

// The pixels of the PNG at `path` as floats, as OpenImageIO's reader gives them with
// "oiio:UnassociatedAlpha" (the stored values, code / (2^bits - 1), alpha never multiplied in),
// when the file is an 8- or 16-bit grey, grey + alpha, RGB or RGBA image, not interlaced,
// without a tRNS chunk, of width x height with `channels` channels, and libpng reads it from
// signature to IEND without an error or a warning (a CRC, truncated or extra image data).
// Returns false otherwise, `pixels` then undefined: the caller reads the file its usual way,
// which reports any damage.
bool decodePngPixels(const std::filesystem::path& path, int width, int height, int channels,
                     std::vector<float>& pixels);

}  // namespace illum
