// A texture's PNG decoded by libpng directly, for the .tx conversion (texture_cache.cpp): one
// pass over the file where OpenImageIO's reader needs the damage check's full inflate first
// (image_check.h: libpng's default handlers print its errors to stderr, ours only record them).
// The common layouts only; anything else is left to OpenImageIO.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace illum {

// The stored codes of the PNG at `path` (interleaved channels, rows top first; alpha never
// multiplied in, as OpenImageIO reads them with "oiio:UnassociatedAlpha"), in `codes` as
// bytes, or for *bits 16 as native uint16 pairs, when the file is an 8- or 16-bit grey, grey +
// alpha, RGB or RGBA image, not interlaced, without a tRNS or sBIT chunk, of width x height
// with `channels` channels, and libpng reads it from signature to IEND without an error or a
// warning (a CRC, truncated or extra image data). Returns false otherwise, `codes` then
// undefined: the caller reads the file its usual way, which reports any damage.
bool decodePngCodes(const std::filesystem::path& path, int width, int height, int channels,
                    std::vector<uint8_t>& codes, int* bits);

}  // namespace illum
