// What the fuzz targets found (tests/fuzz), each as the behaviour its fix gives; the inputs
// themselves are replayed by tests/unit/fuzz_replay.
#include <gtest/gtest.h>

#include "scene/auto_view.h"
#include "scene/mesh_builder.h"
#include "scene/mtl_parser.h"
#include "scene/obj_parser.h"
#include "scene/scene_description.h"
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

// --set light.99999999999999999999999.type=point: std::stoul threw out_of_range, and the user saw
// only "stoul" (fuzz_scene_file). An index beyond any array is past its end, said as such.
TEST(FuzzFindings, AHugeArrayIndexInSetIsPastTheEnd) {
  testing::TempDir dir("fuzz-set-index");
  auto scene = dir.write("s.toml", "obj = \"x.obj\"\n[[light]]\ntype = \"point\"\n");
  for (const std::string index : {"99999999999999999999999", "18446744073709551616", "2"}) {
    try {
      loadSceneDescription(scene, {"light." + index + ".type=\"spot\""});
      ADD_FAILURE() << index << " was accepted";
    } catch (const OverrideError& e) {
      EXPECT_NE(std::string(e.what()).find("index " + index + " is past the end (1 entries)"),
                std::string::npos)
          << e.what();
    }
  }
  // The next index appends a light; a negative or signed one is not an index.
  EXPECT_EQ(loadSceneDescription(scene, {"light.1.type=\"spot\""}).lights.size(), 2u);
  for (const std::string index : {"-1", "+1", "1x"})
    EXPECT_THROW(loadSceneDescription(scene, {"light." + index + ".type=\"spot\""}), OverrideError)
        << index;
}

// A triangle with corners at 1e11: the float length of its normal overflowed to infinity,
// which the auto view's exact area sum cannot take (UBSan, fuzz_scene_folder). Lengths are
// taken in double, so such a model still has a direction.
TEST(FuzzFindings, HugeTrianglesStillWeighTheAutoView) {
  Diagnostics d;
  const ObjData o = parseObjText("v -1e11 -1e11 5e11\nv 1e11 -1e11 5e11\nv 0 1e11 5e11\nf 1 2 3\n",
                                 "t.obj", d, 1);
  Bounds3f b;
  const TriangleMesh m = buildTriangleMesh(o, {}, &b);
  const AutoView v = chooseAutoView(m, b, CameraDesc());
  EXPECT_EQ(v.up, Vec3f(0, 0, 1));
  EXPECT_NE(v.upReason.find("faces +z"), std::string::npos) << v.upReason;
}

}  // namespace
}  // namespace illum
