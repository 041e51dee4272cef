// EXR output and input through OpenEXR (DESIGN.md §8).
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "film/film.h"
#include "film/image.h"

namespace illum {

// Metadata written into the EXR header. Strings go in as string attributes under their own key
// (we namespace ours as "illum/..."); the few standard/pbrt-compatible ones are typed:
// renderTimeSeconds (float), samplesPerPixel (int), chromaticities (Rec.709/D65 primaries).
// A string key that clashes with an attribute illum writes itself (compression, channels,
// renderTimeSeconds, chromaticities, ...) is an error rather than a silent overwrite.
struct ExrMetadata {
  std::map<std::string, std::string> strings;
  float renderTimeSeconds = 0.0f;  // written when > 0 (0 = unknown, e.g. a --diff image)
  int samplesPerPixel = 0;         // written when > 0
  bool writeChromaticities = true;
};

struct ExrWriteOptions {
  bool half = false;  // --half: 16-bit float channels; default 32-bit float
  // No compression: for a progress image that the next pass replaces (lookdev --watch), which
  // then takes about 4 ms instead of 27 for 512x512 (4 MB instead of 1.5).
  bool uncompressed = false;
};

// Writes RGBA (data window = display window = the image, INCREASING_Y) with lossless ZIP
// compression, atomically (missing parent directories are created): a temporary file in the same
// directory is written and renamed over `path`, so a failure never leaves a partial file. Returns
// an empty string on success, else a message saying what failed.
// OpenEXR's worker threads for compressing line blocks (ZIP is most of a 512x512 write, which
// lookdev --watch does after every pass), for a file of `pixels` pixels: none for small files,
// else the pool, started on first use. A file's bytes do not depend on it: each block is
// compressed on its own and written in order.
int exrThreadCount(size_t pixels);

// zlib level of our ZIP-compressed EXRs. Rendered radiance is noise in its low mantissa bits,
// which no level compresses: level 1 writes a 512x512 RGBA float image in about 27 ms against
// 40-50 ms at OpenEXR's default, for a file 1.3% larger (bench/README).
inline constexpr int kExrZipLevel = 1;

std::string writeExr(const std::filesystem::path& path, const ImageRGBA& image,
                     const ExrMetadata& metadata, const ExrWriteOptions& options = {});

// Writes a film's resolved image: RGBA and the AOV planes as channels of one part (planes
// always 32-bit float, whatever options.half), with the full image (fullWidth x fullHeight) as
// the display window and the film's region as the data window (a crop or tile).
std::string writeExr(const std::filesystem::path& path, const FilmImage& image, int fullWidth,
                     int fullHeight, const ExrMetadata& metadata,
                     const ExrWriteOptions& options = {});

// Everything readExrContents() gives: the data window's RGBA, where it lies in the display
// window, every other channel as a float plane, and the string attributes.
struct ExrContents {
  ImageRGBA rgba;
  PixelRegion dataWindow;
  int displayWidth = 0, displayHeight = 0;
  std::vector<FilmImage::Plane> planes;  // channels other than R, G, B, A, in file order
  std::map<std::string, std::string> metadata;
  bool hasAlpha = false;    // the file has an A channel (rgba's A is 1 when it has none)
  int samplesPerPixel = 0;  // the samplesPerPixel attribute, 0 when absent
};
std::string readExrContents(const std::filesystem::path& path, ExrContents& out);

// Reads the first part's R, G, B (and A if present; else A = 1) as float. Returns an empty
// string on success, else a message. `metadata`, when given, receives every string attribute.
std::string readExr(const std::filesystem::path& path, ImageRGBA& image,
                    std::map<std::string, std::string>* metadata = nullptr);

// The string attributes of the first part's header alone (no pixels are read): cheap for
// polling large files. Returns "" or a message.
std::string readExrMetadata(const std::filesystem::path& path,
                            std::map<std::string, std::string>& metadata);

}  // namespace illum
