// What the fuzz targets found (tests/fuzz), each as the behaviour its fix gives; the inputs
// themselves are replayed by tests/unit/fuzz_replay.
#include <gtest/gtest.h>

#include "scene/mtl_parser.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::hasWarning;

// -texres 22222222220 was converted to int (undefined behaviour: UBSan, fuzz_texture_options).
TEST(FuzzFindings, TexresBeyondIntIsRefusedWithAWarning) {
  Diagnostics d;
  MtlLibrary lib = parseMtlText(
      "newmtl m\nmap_Kd -texres 22222222220 a.png\nmap_Ks -texres 16777216 b.png\n", "t.mtl", d);
  ASSERT_EQ(lib.materials.size(), 1u);
  const MtlMaterial& m = lib.materials[0];
  ASSERT_TRUE(m.map_Kd && m.map_Ks);
  EXPECT_EQ(m.map_Kd->options.texres, 0);  // not given
  EXPECT_EQ(m.map_Kd->file, "a.png");
  EXPECT_EQ(m.map_Ks->options.texres, 16777216);
  EXPECT_TRUE(hasWarning(d, 2, "-texres expects a positive integer up to 16777216"));
  EXPECT_EQ(d.warningCount(), 1u);
}

}  // namespace
}  // namespace illum
