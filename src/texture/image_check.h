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
// neither format: the other readers report their own errors).
std::string imageFileDamage(const std::filesystem::path& path);

// The same for the bytes of a file.
std::string imageBytesDamage(std::string_view bytes);

// An OpenImageIO error message on one line (its decoders report several lines).
std::string oneLine(std::string message);

}  // namespace illum
