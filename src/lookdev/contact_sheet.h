// The lookdev contact sheet (issue #10): a grid of one cell per material (or sweep value),
// each a render with a label band under it (name, illum model, key values) drawn with
// OpenImageIO's text rendering through the imaging module. Written as EXR (part "sheet" and
// one part per cell, its data window where the cell is) and as a PNG preview.
#pragma once

#include <string>
#include <vector>

#include "film/exr_parts.h"
#include "film/film.h"
#include "film/image.h"

namespace illum {

struct SheetCell {
  std::string name;                // unique part name, also the label's first line
  std::vector<std::string> lines;  // the label, name first
  ImageRGBA render;                // RGBA as rendered: alpha = coverage + ground shadow
  ImageRGBA display;               // with the ground's shadow applied (displayComposite)
};

struct SheetLayout {
  int columns = 1, rows = 1;
  int cellWidth = 0, cellHeight = 0;  // the render
  int labelHeight = 0;                // the band under it (0: no labels)
  int fontSize = 12;
  int gap = 4;
  int width() const { return columns * cellWidth + (columns + 1) * gap; }
  int height() const { return rows * (cellHeight + labelHeight) + (rows + 1) * gap; }
  PixelRegion imageRect(size_t i) const;
  PixelRegion labelRect(size_t i) const;
};

// `columns` 0: up to four in a row, else a square-ish grid. `labelLines`: lines per label.
SheetLayout layoutSheet(size_t count, int cellWidth, int cellHeight, int columns, int labelLines);

// The render as a viewer should see it: where no surface was met (environment and the
// invisible shadow-matte ground: materialid 0) the colour is darkened by the shadow in alpha;
// alpha becomes 1. Without a materialid plane the RGB is kept.
ImageRGBA displayComposite(const FilmImage& image);

// The sheet: cells' display images and labels on a dark background. A text problem (no font)
// goes to *textError and leaves that label blank.
ImageRGBA composeSheet(const std::vector<SheetCell>& cells, const SheetLayout& layout,
                       std::string* textError);

// Part "sheet" (the composed sheet) and one part per cell (its render, raw RGBA).
std::vector<ExrPart> sheetParts(const ImageRGBA& sheet, const std::vector<SheetCell>& cells,
                                const SheetLayout& layout);

// A part name from a label: letters, digits and ._-=,+ kept, others '_'; unique among `used`.
std::string cellPartName(const std::string& label, std::vector<std::string>& used);

}  // namespace illum
