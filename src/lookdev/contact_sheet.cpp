#include "lookdev/contact_sheet.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "imaging/imaging.h"

namespace illum {

namespace {

constexpr float kBackground = 0.01f, kLabelBand = 0.03f;
const Vec3f kTextColor(0.75f), kNameColor(1.0f);

void fill(ImageRGBA& image, const PixelRegion& r, float v) {
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      float* p = image.at(x, y);
      p[0] = p[1] = p[2] = v;
      p[3] = 1;
    }
}

}  // namespace

PixelRegion SheetLayout::imageRect(size_t i) const {
  const int c = int(i) % columns, r = int(i) / columns;
  const int x0 = gap + c * (cellWidth + gap), y0 = gap + r * (cellHeight + labelHeight + gap);
  return {x0, y0, x0 + cellWidth, y0 + cellHeight};
}

PixelRegion SheetLayout::labelRect(size_t i) const {
  const PixelRegion a = imageRect(i);
  return {a.x0, a.y1, a.x1, a.y1 + labelHeight};
}

SheetLayout layoutSheet(size_t count, int cellWidth, int cellHeight, int columns, int labelLines) {
  SheetLayout l;
  count = std::max<size_t>(count, 1);
  l.columns = columns > 0  ? columns
              : count <= 4 ? int(count)
                           : int(std::ceil(std::sqrt(double(count))));
  l.columns = std::min<int>(l.columns, int(count));
  l.rows = int((count + size_t(l.columns) - 1) / size_t(l.columns));
  l.cellWidth = cellWidth;
  l.cellHeight = cellHeight;
  l.fontSize = std::clamp(cellWidth / 16, 9, 20);
  l.labelHeight = labelLines > 0 ? labelLines * (l.fontSize + 4) + 6 : 0;
  l.gap = std::clamp(cellWidth / 64, 2, 8);
  return l;
}

ImageRGBA displayComposite(const FilmImage& image) {
  ImageRGBA out = image.rgba;
  const FilmImage::Plane* ids = nullptr;
  for (const auto& p : image.planes)
    if (p.name == "materialid") ids = &p;
  for (size_t i = 0, n = size_t(out.width) * size_t(out.height); i < n; ++i) {
    float* p = &out.pixels[4 * i];
    if (ids && ids->values[i] == 0) {
      const float keep = 1 - std::clamp(p[3], 0.0f, 1.0f);
      p[0] *= keep;
      p[1] *= keep;
      p[2] *= keep;
    }
    p[3] = 1;
  }
  return out;
}

ImageRGBA composeSheet(const std::vector<SheetCell>& cells, const SheetLayout& l,
                       std::string* textError) {
  ImageRGBA sheet(l.width(), l.height());
  fill(sheet, {0, 0, sheet.width, sheet.height}, kBackground);
  for (size_t i = 0; i < cells.size(); ++i) {
    const PixelRegion a = l.imageRect(i);
    const ImageRGBA& src = cells[i].display;
    for (int y = 0; y < std::min(src.height, a.height()); ++y)
      for (int x = 0; x < std::min(src.width, a.width()); ++x)
        std::copy_n(src.at(x, y), 4, sheet.at(a.x0 + x, a.y0 + y));
    if (l.labelHeight <= 0) continue;
    const PixelRegion band = l.labelRect(i);
    fill(sheet, band, kLabelBand);
    // Each line drawn into the band alone, so that long text is cut at the cell's edge.
    ImageRGBA label(band.width(), band.height());
    fill(label, {0, 0, label.width, label.height}, kLabelBand);
    for (size_t k = 0; k < cells[i].lines.size(); ++k) {
      const int baseline = 3 + int(k + 1) * (l.fontSize + 4) - 3;
      if (baseline > label.height) break;
      std::string err = drawText(label, 4, baseline, cells[i].lines[k], l.fontSize,
                                 k == 0 ? kNameColor : kTextColor);
      if (!err.empty() && textError && textError->empty()) *textError = err;
    }
    for (int y = 0; y < label.height; ++y)
      for (int x = 0; x < label.width; ++x)
        std::copy_n(label.at(x, y), 4, sheet.at(band.x0 + x, band.y0 + y));
  }
  return sheet;
}

std::vector<ExrPart> sheetParts(const ImageRGBA& sheet, const std::vector<SheetCell>& cells,
                                const SheetLayout& l) {
  std::vector<ExrPart> parts;
  ExrPart whole;
  whole.name = "sheet";
  whole.window = {0, 0, sheet.width, sheet.height};
  whole.image = sheet;
  parts.push_back(std::move(whole));
  for (size_t i = 0; i < cells.size(); ++i) {
    ExrPart p;
    p.name = cells[i].name;
    p.window = l.imageRect(i);
    p.image = cells[i].render;
    std::string label;
    for (const std::string& line : cells[i].lines) label += (label.empty() ? "" : "\n") + line;
    p.strings["illum/label"] = label;
    parts.push_back(std::move(p));
  }
  return parts;
}

std::string cellPartName(const std::string& label, std::vector<std::string>& used) {
  std::string s;
  for (char c : label)
    s += std::isalnum(static_cast<unsigned char>(c)) ||
                 std::string_view("._-=,+").find(c) != std::string_view::npos
             ? c
             : '_';
  if (s.empty() || s == "sheet") s = "cell_" + s;
  std::string name = s;
  for (int k = 2; std::find(used.begin(), used.end(), name) != used.end(); ++k)
    name = fmt::format("{}_{}", s, k);
  used.push_back(name);
  return name;
}

}  // namespace illum
