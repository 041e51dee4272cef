#include "texture/image_check.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

namespace illum {

namespace {

uint32_t be32(std::string_view b, size_t i) {
  return uint32_t(uint8_t(b[i])) << 24 | uint32_t(uint8_t(b[i + 1])) << 16 |
         uint32_t(uint8_t(b[i + 2])) << 8 | uint32_t(uint8_t(b[i + 3]));
}

// The bytes of raw (filtered) image data a PNG header calls for (PNG §7.2, §8.2 for Adam7),
// or 0 for a header that is not valid.
uint64_t pngRawBytes(std::string_view ihdr) {
  if (ihdr.size() < 13) return 0;
  const uint64_t w = be32(ihdr, 0), h = be32(ihdr, 4);
  const int depth = uint8_t(ihdr[8]), type = uint8_t(ihdr[9]), interlace = uint8_t(ihdr[12]);
  const int channels = type == 0   ? 1
                       : type == 2 ? 3
                       : type == 3 ? 1
                       : type == 4 ? 2
                       : type == 6 ? 4
                                   : 0;
  if (w == 0 || h == 0 || channels == 0 || depth == 0 || depth > 16) return 0;
  const uint64_t bitsPerPixel = uint64_t(channels) * uint64_t(depth);
  auto rows = [&](uint64_t pw, uint64_t ph) {
    return pw == 0 || ph == 0 ? 0 : ph * (1 + (pw * bitsPerPixel + 7) / 8);
  };
  if (interlace == 0) return rows(w, h);
  static constexpr int kPasses[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                        {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  uint64_t total = 0;
  for (const auto& p : kPasses) {
    const uint64_t x0 = uint64_t(p[0]), y0 = uint64_t(p[1]), dx = uint64_t(p[2]),
                   dy = uint64_t(p[3]);
    total += rows(w > x0 ? (w - x0 + dx - 1) / dx : 0, h > y0 ? (h - y0 + dy - 1) / dy : 0);
  }
  return total;
}

// The PNG's image data (its IDAT chunks, in order) inflated until it gives the `need` bytes
// the header calls for: "" or what is wrong. Stops there, so a stream that would inflate to
// more costs no more.
std::string pngDataDamage(const std::vector<std::string_view>& idat, uint64_t need) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return "";  // (no memory: the decoder will say so)
  std::vector<unsigned char> out(size_t(1) << 16);
  uint64_t got = 0;
  int rc = Z_OK;
  for (size_t k = 0; k < idat.size() && rc == Z_OK && got < need; ++k) {
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(idat[k].data()));
    z.avail_in = uInt(idat[k].size());
    while (rc == Z_OK && got < need && (z.avail_in > 0 || z.avail_out == 0)) {
      z.next_out = out.data();
      z.avail_out = uInt(std::min<uint64_t>(out.size(), need - got));
      rc = inflate(&z, Z_NO_FLUSH);
      got += uint64_t(z.next_out - out.data());
      // Z_BUF_ERROR: no progress was possible. Without input left, more is needed (the next
      // chunk); with input left it cannot happen, but it must never loop: damage then.
      if (rc == Z_BUF_ERROR && z.avail_in == 0) rc = Z_OK;
      if (z.avail_in == 0 && z.avail_out > 0) break;
    }
  }
  const std::string why = z.msg ? z.msg : "";
  inflateEnd(&z);
  if (rc != Z_OK && rc != Z_STREAM_END)
    return fmt::format("the PNG file's image data is damaged ({})",
                       why.empty() ? "a bad compressed stream" : why);
  if (got < need)
    return fmt::format("the PNG file has too little image data ({} of the {} bytes its size needs)",
                       got, need);
  return "";
}

// PNG: the 8-byte signature, then chunks (length, type, data, CRC) up to IEND. `decoding`:
// every chunk's CRC and the image data too.
std::string pngDamage(std::string_view b, bool decoding) {
  size_t i = 8;
  bool sawData = false;
  uint64_t need = 0;
  std::vector<std::string_view> idat;
  while (i + 12 <= b.size()) {
    const uint32_t length = be32(b, i);
    const std::string_view type = b.substr(i + 4, 4);
    if (length > 0x7fffffffu) return fmt::format("a PNG chunk at byte {} has an invalid length", i);
    // (A chunk type is four ASCII letters, PNG §5.3; anything else is not quoted.)
    const bool letters = std::all_of(type.begin(), type.end(), [](char c) {
      return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
    });
    if (i + 12 + size_t(length) > b.size())
      return fmt::format(
          "the PNG file is truncated: its {} chunk at byte {} needs {} bytes, {} remain",
          letters ? "'" + std::string(type) + "'" : std::string("next"), i, 12 + size_t(length),
          b.size() - i);
    const std::string_view data = b.substr(i + 8, length);
    if (decoding) {
      const uLong crc = crc32(crc32(0L, Z_NULL, 0),
                              reinterpret_cast<const Bytef*>(b.data() + i + 4), uInt(4 + length));
      if (crc != be32(b, i + 8 + length))
        return fmt::format("the PNG file is damaged: its {} chunk at byte {} fails its CRC check",
                           letters ? "'" + std::string(type) + "'" : std::string("next"), i);
      if (type == "IHDR") need = pngRawBytes(data);
      if (type == "IDAT") idat.push_back(data);
    }
    if (type == "IDAT") sawData = true;
    if (type == "IEND") {
      if (!sawData) return "the PNG file has no image data (IDAT) before IEND";
      return decoding && need > 0 ? pngDataDamage(idat, need) : "";
    }
    i += 12 + size_t(length);
  }
  return "the PNG file is truncated: it ends before its IEND chunk";
}

// JPEG: SOI, then marker segments; after each SOS, entropy-coded data up to the next marker
// other than a restart (RSTn) or a stuffed 0xFF00; the image ends with EOI.
std::string jpegDamage(std::string_view b) {
  size_t i = 2;
  bool sawScan = false;
  while (i < b.size()) {
    if (uint8_t(b[i]) != 0xff)
      return fmt::format("the JPEG file is damaged: no marker at byte {}", i);
    while (i < b.size() && uint8_t(b[i]) == 0xff) ++i;  // fill bytes
    if (i >= b.size()) break;
    const uint8_t m = uint8_t(b[i++]);
    if (m == 0xd9) return sawScan ? "" : "the JPEG file has no image data (SOS) before EOI";
    if (m == 0x01 || (m >= 0xd0 && m <= 0xd7)) continue;  // TEM, RSTn: no length
    if (i + 2 > b.size()) break;
    const size_t length = size_t(uint8_t(b[i])) << 8 | uint8_t(b[i + 1]);
    if (length < 2)
      return fmt::format("the JPEG file is damaged: a segment at byte {} is invalid", i);
    if (i + length > b.size()) break;
    i += length;
    if (m != 0xda) continue;
    sawScan = true;
    // Entropy-coded data: ends at 0xFF followed by anything but 0x00 or RSTn.
    for (;;) {
      while (i < b.size() && uint8_t(b[i]) != 0xff) ++i;
      if (i + 1 >= b.size()) {
        i = b.size();
        break;
      }
      const uint8_t next = uint8_t(b[i + 1]);
      if (next == 0x00 || (next >= 0xd0 && next <= 0xd7) || next == 0xff) {
        i += next == 0xff ? 1 : 2;
        continue;
      }
      break;  // a marker: the segment loop reads it
    }
  }
  return "the JPEG file is truncated: it ends before its end-of-image marker";
}

}  // namespace

std::string imageBytesDamage(std::string_view b, bool decoding) {
  if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8))
    return pngDamage(b, decoding);
  if (b.size() >= 3 && uint8_t(b[0]) == 0xff && uint8_t(b[1]) == 0xd8 && uint8_t(b[2]) == 0xff)
    return jpegDamage(b);
  return {};
}

std::string imageFileDamage(const std::filesystem::path& path, bool decoding) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  const std::string_view head(magic, size_t(in.gcount()));
  const bool png = head.size() == 8 && head == std::string_view("\x89PNG\r\n\x1a\n", 8);
  const bool jpeg = head.size() >= 3 && uint8_t(head[0]) == 0xff && uint8_t(head[1]) == 0xd8 &&
                    uint8_t(head[2]) == 0xff;
  if (!png && !jpeg) return {};
  in.seekg(0);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  return imageBytesDamage(bytes, decoding);
}

std::string oneLine(std::string message) {
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  std::string out;
  for (char c : message) {
    if (c == '\n')
      out += "; ";
    else
      out.push_back(c);
  }
  return out;
}

}  // namespace illum
