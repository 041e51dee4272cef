// Golden lookdev sheet (issue #10): the MTL spec's example materials (obj-mtl-spec.md §2.11,
// scenes/material-gallery/material-gallery.mtl) on the shader ball under the studio, as one
// contact sheet, against reference_images/lookdev/spec-materials.exr. Labels are left out:
// their pixels depend on the font's version, not on illum.
//
// Regenerate (and say why in the commit):
//   ILLUM_UPDATE_REFERENCES=1 ctest --test-dir build -R LookdevGolden
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_support.h"
#include "test_scene.h"

namespace illum {
namespace {

namespace fs = std::filesystem;
using cli_support::run;

const fs::path kLibrary =
    fs::path(ILLUM_SOURCE_DIR) / "scenes" / "material-gallery" / "material-gallery.mtl";
const fs::path kReference =
    fs::path(ILLUM_SOURCE_DIR) / "reference_images" / "lookdev" / "spec-materials.exr";
// The sheet's settings; the reference was rendered with exactly these.
const std::string kSheet = "--res 96x96 --spp 16 --seed 0 --no-labels -q";
// The golden scenes' thresholds (reference_images/*/NAME.json): per channel 1e-4 and 1%, at
// most 0.02% of the pixels, none by more than 0.5.
const std::string kThresholds =
    "--fail 0.0001 --failrelative 0.01 --failpercent 0.02 --hardfail 0.5 --warn 0 -q";

TEST(LookdevGolden, SpecExampleMaterialsSheetMatchesItsReference) {
  testing::TempDir dir;
  const fs::path sheet = dir.path() / "sheet.exr";
  cli_support::CommandResult r =
      run("lookdev '" + kLibrary.string() + "' -o '" + sheet.string() + "' " + kSheet, dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::exists(sheet));
  const char* update = std::getenv("ILLUM_UPDATE_REFERENCES");
  if (update && *update == '1') {
    fs::create_directories(kReference.parent_path());
    fs::copy_file(sheet, kReference, fs::copy_options::overwrite_existing);
    GTEST_SKIP() << "wrote " << kReference;
  }
  ASSERT_TRUE(fs::exists(kReference)) << "no reference: regenerate with ILLUM_UPDATE_REFERENCES=1";
  r = run("compare '" + kReference.string() + "' '" + sheet.string() + "' " + kThresholds,
          dir.path());
  EXPECT_EQ(r.code, 0) << r.output;

  // The comparison sees a real change: flat green (example 2) 2% darker fails it.
  std::ifstream in(kLibrary);
  std::stringstream text;
  text << in.rdbuf();
  std::string changed = text.str();
  const std::string from = "newmtl flat_green\nKa 0.0 1.0 0.0\nKd 0.0 1.0 0.0\n";
  const size_t at = changed.find(from);
  ASSERT_NE(at, std::string::npos) << "the gallery's flat_green changed: update this test";
  changed.replace(at, from.size(), "newmtl flat_green\nKa 0.0 1.0 0.0\nKd 0.0 0.98 0.0\n");
  // A copy of the gallery's folder, so that its textures resolve the same way.
  fs::copy(kLibrary.parent_path(), dir.path() / "gallery", fs::copy_options::recursive);
  const fs::path library = dir.path() / "gallery" / kLibrary.filename();
  std::ofstream(library, std::ios::trunc) << changed;
  const fs::path other = dir.path() / "changed.exr";
  r = run("lookdev '" + library.string() + "' -o '" + other.string() + "' " + kSheet, dir.path());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("compare '" + kReference.string() + "' '" + other.string() + "' " + kThresholds,
          dir.path());
  EXPECT_EQ(r.code, 2) << "a 2% change to one material must fail\n" << r.output;
}

}  // namespace
}  // namespace illum
