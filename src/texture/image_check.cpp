#include "texture/image_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>

namespace illum {

namespace {

uint32_t be32(std::string_view b, size_t i) {
  return uint32_t(uint8_t(b[i])) << 24 | uint32_t(uint8_t(b[i + 1])) << 16 |
         uint32_t(uint8_t(b[i + 2])) << 8 | uint32_t(uint8_t(b[i + 3]));
}

// PNG: the 8-byte signature, then chunks (length, type, data, CRC) up to IEND.
std::string pngDamage(std::string_view b) {
  size_t i = 8;
  bool sawData = false;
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
    if (type == "IDAT") sawData = true;
    if (type == "IEND") return sawData ? "" : "the PNG file has no image data (IDAT) before IEND";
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

std::string imageBytesDamage(std::string_view b) {
  if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8))
    return pngDamage(b);
  if (b.size() >= 3 && uint8_t(b[0]) == 0xff && uint8_t(b[1]) == 0xd8 && uint8_t(b[2]) == 0xff)
    return jpegDamage(b);
  return {};
}

std::string imageFileDamage(const std::filesystem::path& path) {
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
  return imageBytesDamage(bytes);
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
