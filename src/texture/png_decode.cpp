#include "texture/png_decode.h"

#include <png.h>

#include <bit>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <new>

namespace illum {

namespace {

// libpng's error and warning handlers: an error ends the read (longjmp back into
// decodePngPixels), a warning (an ancillary chunk's CRC, extra image data) marks it, and
// neither prints anything.
struct ReadState {
  bool warned = false;
};
[[noreturn]] void onError(png_structp png, png_const_charp) { std::longjmp(png_jmpbuf(png), 1); }
void onWarning(png_structp png, png_const_charp) {
  static_cast<ReadState*>(png_get_error_ptr(png))->warned = true;
}

struct File {
  std::FILE* f;
  ~File() {
    if (f) std::fclose(f);
  }
};

// The two halves of the read, each between its own setjmp and its end: nothing here owns memory
// or has a destructor, so a longjmp out of libpng leaves nothing behind (the caller frees
// libpng's structures and the buffers, which it allocates between the two once the header has
// given the depth).

// The header: the image's bit depth (8 or 16) in *bits when it has a layout decodePngCodes
// reads, width x height with `channels` channels; false otherwise.
bool readHeader(png_structp png, png_infop info, std::FILE* f, int width, int height, int channels,
                int* bits) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, f);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int depth = 0, colorType = 0, interlace = 0;
  png_get_IHDR(png, info, &w, &h, &depth, &colorType, &interlace, nullptr, nullptr);
  const bool layout = colorType == PNG_COLOR_TYPE_GRAY || colorType == PNG_COLOR_TYPE_GRAY_ALPHA ||
                      colorType == PNG_COLOR_TYPE_RGB || colorType == PNG_COLOR_TYPE_RGB_ALPHA;
  // (tRNS would add an alpha channel and sBIT might be read as a scale: left to OpenImageIO.)
  if (!layout || (depth != 8 && depth != 16) || interlace != PNG_INTERLACE_NONE ||
      png_get_valid(png, info, PNG_INFO_tRNS) || png_get_valid(png, info, PNG_INFO_sBIT) ||
      w != png_uint_32(width) || h != png_uint_32(height) ||
      int(png_get_channels(png, info)) != channels)
    return false;
  if (depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != size_t(width) * size_t(channels) * size_t(depth / 8))
    return false;
  *bits = depth;
  return true;
}

// The rows, then the chunks after the image data and their CRCs, to IEND.
bool readImage(png_structp png, png_infop end, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, end);
  return true;
}

}  // namespace

bool decodePngCodes(const std::filesystem::path& path, int width, int height, int channels,
                    std::vector<uint8_t>& codes, int* bits) {
  if (width <= 0 || height <= 0 || channels <= 0 || channels > 4) return false;
  const size_t values = size_t(width) * size_t(height) * size_t(channels);
  File file{std::fopen(path.c_str(), "rb")};
  if (!file.f) return false;
  ReadState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, onError, onWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png), end = png_create_info_struct(png);
  int depth = 0;
  bool read = info && end && readHeader(png, info, file.f, width, height, channels, &depth);
  std::vector<png_bytep> rows;
  if (read) {
    const size_t rowBytes = size_t(width) * size_t(channels) * size_t(depth / 8);
    try {
      codes.resize(values * size_t(depth / 8));
      rows.resize(size_t(height));
    } catch (const std::bad_alloc&) {
      read = false;  // (the usual read then reports the size)
    }
    if (read) {
      for (int y = 0; y < height; ++y) rows[size_t(y)] = codes.data() + size_t(y) * rowBytes;
      read = readImage(png, end, rows.data());
    }
  }
  png_destroy_read_struct(&png, info ? &info : nullptr, end ? &end : nullptr);
  if (!read || state.warned) return false;
  *bits = depth;
  return true;
}

}  // namespace illum
