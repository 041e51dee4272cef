// Sweeps edit the material's statements; the sheet lays cells out, labels them with real
// text, and its EXR keeps one part per cell; the stage swaps materials without a BVH build.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "film/exr_parts.h"
#include "integrators/renderer.h"
#include "lookdev/contact_sheet.h"
#include "lookdev/lookdev_stage.h"
#include "lookdev/material_library.h"
#include "lookdev/sweep.h"
#include "scene/mtl_parser.h"

namespace illum {
namespace {

MtlMaterial parseOne(const std::string& text) {
  Diagnostics d;
  MtlLibrary lib = parseMtlText(text, "test.mtl", d);
  EXPECT_EQ(d.warningCount(), 0u) << text;
  return lib.materials.empty() ? MtlMaterial{} : lib.materials.front();
}

TEST(Sweep, ScalarsColoursIllumAndTextureOptions) {
  // Sets `text` to the block with value i of the axis applied; returns the error.
  auto apply = [](const std::string& block, const SweepAxis& axis, size_t i) {
    std::string text;
    const std::string error = applySweep(block, axis, i, text);
    EXPECT_EQ(error, "");
    return text;
  };
  SweepAxis ns;
  ASSERT_EQ(parseSweep("Ns=10,50,200,1000", ns), "");
  ASSERT_EQ(ns.values.size(), 4u);
  EXPECT_EQ(ns.label(2), "Ns=200");
  const std::string block = "newmtl m\nKd 0.5 0.5 0.5\nNs 7 # old\nmap_Kd -s 3 tex.png\nillum 2\n";
  MtlMaterial m = parseOne(apply(block, ns, 2));
  EXPECT_EQ(m.Ns.value_or(0), 200.0f);

  SweepAxis kd;
  ASSERT_EQ(parseSweep("Kd=0.8,0.2,0.2;0.2,0.8,0.2", kd), "");
  ASSERT_EQ(kd.values.size(), 2u);
  m = parseOne(apply(block, kd, 1));
  EXPECT_EQ(m.Kd->rgb, Vec3f(0.2f, 0.8f, 0.2f));

  SweepAxis il;
  ASSERT_EQ(parseSweep("illum=2,3,5", il), "");
  EXPECT_EQ(parseOne(apply(block, il, 2)).illum.value_or(0), 5.0f);

  SweepAxis s;
  ASSERT_EQ(parseSweep("map_Kd.-s=1,2,4", s), "");
  EXPECT_EQ(s.option, "-s");
  m = parseOne(apply(block, s, 2));
  ASSERT_TRUE(m.map_Kd);
  EXPECT_EQ(m.map_Kd->file, "tex.png");
  EXPECT_EQ(m.map_Kd->options.scale, Vec3f(4.0f, 1.0f, 1.0f));  // the later -s wins

  std::string untouched = "unchanged";
  const std::string error = applySweep("newmtl m\nKd 1 1 1\n", s, 0, untouched);
  EXPECT_NE(error.find("no map_Kd"), std::string::npos);
  EXPECT_EQ(untouched, "unchanged");
  for (const char* bad : {"Ns", "=1,2", "Ns=1,,2", "Kd.-s=1", "N s=1"}) {
    SweepAxis axis;
    EXPECT_NE(parseSweep(bad, axis), "") << bad;
  }
}

TEST(ContactSheet, LayoutLabelsAndParts) {
  const SheetLayout l = layoutSheet(3, 64, 48, 0, 3);
  EXPECT_EQ(l.columns, 3);
  EXPECT_EQ(l.rows, 1);
  EXPECT_EQ(layoutSheet(9, 64, 48, 0, 3).columns, 3);
  EXPECT_EQ(layoutSheet(6, 64, 48, 2, 3).rows, 3);
  std::vector<SheetCell> cells(3);
  std::vector<std::string> used;
  for (int i = 0; i < 3; ++i) {
    cells[size_t(i)].name = cellPartName(i == 2 ? "a b" : "a b", used);
    cells[size_t(i)].lines = {"material", "illum 2", "Kd 0.8"};
    cells[size_t(i)].render = cells[size_t(i)].display = ImageRGBA(64, 48);
  }
  EXPECT_EQ(cells[0].name, "a_b");
  EXPECT_EQ(cells[1].name, "a_b_2");
  std::string textError;
  const ImageRGBA sheet = composeSheet(cells, l, &textError);
  ASSERT_TRUE(textError.empty()) << textError;
  // Text pixels in every label band: far brighter than the band.
  for (size_t i = 0; i < 3; ++i) {
    const PixelRegion band = l.labelRect(i);
    int bright = 0;
    for (int y = band.y0; y < band.y1; ++y)
      for (int x = band.x0; x < band.x1; ++x) bright += sheet.at(x, y)[0] > 0.4f;
    EXPECT_GT(bright, 40) << "cell " << i;
  }
  const auto dir = std::filesystem::temp_directory_path() / "illum_sheet_test";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(
      writeExrParts(dir / "s.exr", sheetParts(sheet, cells, l), sheet.width, sheet.height, {}), "");
  std::vector<ExrPart> parts;
  ASSERT_EQ(readExrParts(dir / "s.exr", parts), "");
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[0].name, "sheet");
  EXPECT_EQ(parts[2].name, "a_b_2");
  EXPECT_EQ(parts[2].window, l.imageRect(1));
  EXPECT_EQ(parts[3].strings["illum/label"], "material\nillum 2\nKd 0.8");
}

TEST(LookdevStage, MaterialSwapsKeepTheBvhAndChangeTheImage) {
  StageOptions o;
  o.width = o.height = 24;
  o.geometry.detail = 24;
  LookdevStage stage(o);
  EXPECT_EQ(stage.bvhBuilds(), 1);
  RenderSettings s;
  s.width = s.height = 24;
  s.spp = 2;
  s.threads = 1;
  auto mean = [&](const MtlMaterial& m) {
    Diagnostics d;
    stage.setMaterial(m, d);
    const ImageRGBA img = renderImage(stage.scene(), s, nullptr, nullptr);
    Vec3f sum(0.0f);
    for (int y = 8; y < 16; ++y)
      for (int x = 8; x < 16; ++x) sum += Vec3f(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2]);
    return sum;
  };
  const Vec3f red = mean(parseOne("newmtl r\nKd 0.8 0.05 0.05\nillum 1\n"));
  const Vec3f green = mean(parseOne("newmtl g\nKd 0.05 0.8 0.05\nillum 1\n"));
  EXPECT_GT(red.x, 3 * red.y);
  EXPECT_GT(green.y, 3 * green.x);
  EXPECT_EQ(stage.bvhBuilds(), 1);
  EXPECT_EQ(stage.textureLoads(), 0);
  // Turning the environment changes the light, not the BVH.
  stage.setEnvironmentRotation(90);
  EXPECT_EQ(stage.bvhBuilds(), 1);
}

// A stage left to choose its ball's segments fits them to its framing and resolution: 56 for
// the full view at 512x512 (ballSegmentsForView), more for the close-up and for a larger image,
// and the mesh follows; an explicit detail is kept.
TEST(LookdevStage, BallSegmentsFollowTheViewUnlessGiven) {
  auto stageWith = [](int size, bool closeup, int detail) {
    StageOptions o;
    o.width = o.height = size;
    o.closeup = closeup;
    o.geometry.detail = detail;
    return std::make_unique<LookdevStage>(o);
  };
  const auto full = stageWith(512, false, 0), close = stageWith(512, true, 0),
             large = stageWith(2048, false, 0), given = stageWith(512, false, 24);
  EXPECT_EQ(full->options().geometry.detail, 56);
  EXPECT_GT(close->options().geometry.detail, 56);
  EXPECT_GT(large->options().geometry.detail, close->options().geometry.detail);
  EXPECT_EQ(given->options().geometry.detail, 24);
  EXPECT_LT(full->model().mesh.triangleCount(), large->model().mesh.triangleCount());
  EXPECT_LT(given->model().mesh.triangleCount(), full->model().mesh.triangleCount());
}

TEST(MaterialLibrary, BlocksAndLabels) {
  const auto dir = std::filesystem::temp_directory_path() / "illum_library_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "lib.mtl") << "# lib\nnewmtl a\nKd 0.8 0.2 0.2\nNs 50\nillum 2\n\n"
                                    "newmtl b\nPm 1\nPr 0.3\n";
  Diagnostics d;
  MaterialLibrary lib = loadMaterialLibrary(dir / "lib.mtl", {}, d);
  ASSERT_EQ(lib.blocks.size(), 2u);
  EXPECT_EQ(lib.blocks[0].rfind("newmtl a\n", 0), 0u);
  EXPECT_EQ(lib.blocks[1], "newmtl b\nPm 1\nPr 0.3\n");
  EXPECT_EQ(materialIllumLabel(*lib.find("a")), "illum 2");
  EXPECT_EQ(materialKeyValues(*lib.find("a")), "Kd 0.8 0.2 0.2  Ns 50");
  EXPECT_EQ(materialIllumLabel(*lib.find("b")), "illum (none), PBR");
}

// A UTF-16 library is refused with its encoding and the conversion, not as one that "defines
// no material" (obj-mtl-spec.md §1.1: MTL files are ASCII).
TEST(MaterialLibrary, WideEncodingIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() / "illum_library_test";
  std::filesystem::create_directories(dir);
  const std::string ascii = "newmtl red\nKd 0.7 0.1 0.1\n";
  std::string utf16 = "\xff\xfe";
  for (char c : ascii) utf16 += std::string{c, '\0'};
  std::ofstream(dir / "u16.mtl", std::ios::binary) << utf16;
  Diagnostics d;
  try {
    loadMaterialLibrary(dir / "u16.mtl", {}, d);
    FAIL() << "a UTF-16 library loaded";
  } catch (const LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("UTF-16"), std::string::npos) << what;
    EXPECT_NE(what.find("iconv"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace illum
