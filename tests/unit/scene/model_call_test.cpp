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

}  // namespace
}  // namespace illum
