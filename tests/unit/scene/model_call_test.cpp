// A `call`ed file's mtllib resolves next to that file (it was written there), and a missing one
// is reported at the called file's own line.
#include <gtest/gtest.h>

#include "scene/model.h"
#include "scene_test_util.h"

namespace illum {
namespace {

TEST(ModelLoader, MtllibInACalledFileResolvesBesideIt) {
  testing::TempDir dir("model-call");
  dir.write("parts/part.obj",
            "mtllib part.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
            "mtllib nowhere.mtl\n");
  dir.write("parts/part.mtl", "newmtl red\nKd 1 0 0\n");
  dir.write("main.obj", "call parts/part.obj\n");
  Diagnostics d;
  Model m = loadModel(dir.path() / "main.obj", {}, d);
  ASSERT_EQ(m.libraries.size(), 1u);
  ASSERT_EQ(m.materials.size(), 2u);
  EXPECT_EQ(m.materials[1].name, "red");
  ASSERT_TRUE(m.materials[1].Kd.has_value());
  EXPECT_EQ(m.materials[1].Kd->rgb, Vec3f(1, 0, 0));
  bool reported = false;
  for (const auto& w : d.all())
    if (w.message.find("nowhere.mtl") != std::string::npos) {
      reported = true;
      EXPECT_NE(w.file.find("part.obj"), std::string::npos) << w.file;
      EXPECT_EQ(w.line, 7);
    }
  EXPECT_TRUE(reported);
}

// A `usemtl` of an undefined material in a called file is reported at that file's own line, not
// at the same line number of the calling file.
TEST(ModelLoader, UndefinedMaterialInACalledFileNamesThatFile) {
  testing::TempDir dir("model-call-usemtl");
  dir.write("part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nusemtl nowhere\nf -3 -2 -1\n");
  dir.write("main.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ncall part.obj\n");
  Diagnostics d;
  loadModel(dir.path() / "main.obj", {}, d);
  int reported = 0;
  for (const auto& w : d.all())
    if (w.message.find("'nowhere' is not defined") != std::string::npos) {
      ++reported;
      EXPECT_TRUE(w.file.ends_with("part.obj")) << w.file;
      EXPECT_EQ(w.line, 5);
    }
  EXPECT_EQ(reported, 1);
}

}  // namespace
}  // namespace illum
