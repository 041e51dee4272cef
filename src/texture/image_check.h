// Damaged PNG and JPEG files (reliability issue #11, defect 8). OpenImageIO 2.4 reads a JPEG
// cut short without an error (libjpeg pads it with grey and only warns), so a truncated texture
// was converted and cached as if whole. Before an image is used, its container structure is
// walked to its end marker: PNG chunks to IEND, JPEG segments and entropy-coded data to EOI.
// Damage inside the compressed data that the decoders report is surfaced from their errors.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace illum {

// Why the PNG or JPEG file at `path` is damaged ("" when its structure is whole, or when it is
// neither format: the other readers report their own errors). `decoding`: the image is about
// to be decoded, so a PNG's data is checked too: every chunk's CRC, and the image data
// inflated to the size its header needs (libpng prints its errors for these to stderr before
// OpenImageIO sees them, which broke `--progress json`'s one JSON object per line).
std::string imageFileDamage(const std::filesystem::path& path, bool decoding = false);

// The same for the bytes of a file.
std::string imageBytesDamage(std::string_view bytes, bool decoding = false);

// An OpenImageIO error message on one line (its decoders report several lines).
std::string oneLine(std::string message);

}  // namespace illum
