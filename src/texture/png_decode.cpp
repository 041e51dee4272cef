#include "texture/png_decode.h"

#include <png.h>

#include <bit>
#include <csetjmp>
#include <cstdint>
#include <cstdio>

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

// The read itself, between setjmp and the end: nothing here owns memory or has a destructor,
// so a longjmp out of libpng leaves nothing behind (the caller frees libpng's structures).
bool readRows(png_structp png, png_infop info, png_infop end, std::FILE* f, int width, int height,
              int channels, uint8_t* raw, png_bytep* rows, int* depth) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, f);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int bits = 0, colorType = 0, interlace = 0;
  png_get_IHDR(png, info, &w, &h, &bits, &colorType, &interlace, nullptr, nullptr);
  const bool layout = colorType == PNG_COLOR_TYPE_GRAY || colorType == PNG_COLOR_TYPE_GRAY_ALPHA ||
                      colorType == PNG_COLOR_TYPE_RGB || colorType == PNG_COLOR_TYPE_RGB_ALPHA;
  // (tRNS would add an alpha channel and sBIT might be read as a scale: left to OpenImageIO.)
  if (!layout || (bits != 8 && bits != 16) || interlace != PNG_INTERLACE_NONE ||
      png_get_valid(png, info, PNG_INFO_tRNS) || png_get_valid(png, info, PNG_INFO_sBIT) ||
      w != png_uint_32(width) || h != png_uint_32(height) ||
      int(png_get_channels(png, info)) != channels)
    return false;
  if (bits == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  png_read_update_info(png, info);
  const size_t rowBytes = size_t(width) * size_t(channels) * size_t(bits / 8);
  if (png_get_rowbytes(png, info) != rowBytes) return false;
  for (int y = 0; y < height; ++y) rows[y] = raw + size_t(y) * rowBytes;
  png_read_image(png, rows);
  png_read_end(png, end);  // the chunks after the image data, and their CRCs, to IEND
  *depth = bits;
  return true;
}

}  // namespace

bool decodePngCodes(const std::filesystem::path& path, int width, int height, int channels,
                    std::vector<uint8_t>& codes, int* bits) {
  if (width <= 0 || height <= 0 || channels <= 0 || channels > 4) return false;
  const size_t values = size_t(width) * size_t(height) * size_t(channels);
  File file{std::fopen(path.c_str(), "rb")};
  if (!file.f) return false;
  // Room for 16 bits per value, and the row pointers, before the read: nothing is allocated
  // inside it.
  codes.resize(values * 2);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  ReadState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, onError, onWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png), end = png_create_info_struct(png);
  int depth = 0;
  const bool read =
      info && end &&
      readRows(png, info, end, file.f, width, height, channels, codes.data(), rows.data(), &depth);
  png_destroy_read_struct(&png, info ? &info : nullptr, end ? &end : nullptr);
  if (!read || state.warned) return false;
  codes.resize(values * size_t(depth / 8));
  *bits = depth;
  return true;
}

}  // namespace illum
