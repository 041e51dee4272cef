#include "core/warp.h"

#include <gtest/gtest.h>

#include "core/math.h"

namespace illum {
namespace {

TEST(Warp, CosineHemisphereIsUnitAndUpper) {
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) {
      Vec3f w = squareToCosineHemisphere({(i + 0.5f) / 64, (j + 0.5f) / 64});
      EXPECT_NEAR(length(w), 1.0f, 1e-5f);
      EXPECT_GE(w.z, 0.0f);
    }
}

TEST(Warp, TriangleBarycentricsStayInside) {
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 32; ++j) {
      Vec2f b = squareToTriangle({i / 32.0f, j / 32.0f});
      EXPECT_GE(b.x, 0.0f);
      EXPECT_GE(b.y, 0.0f);
      EXPECT_LE(b.x + b.y, 1.0f + 1e-6f);
    }
}

TEST(Frame, IsOrthonormalForAllNormals) {
  for (Vec3f n : {Vec3f(0, 0, 1), Vec3f(0, 0, -1), Vec3f(1, 0, 0), normalize(Vec3f(1, 2, 3)),
                  normalize(Vec3f(-1e-4f, 0, -1))}) {
    Frame f(n);
    EXPECT_NEAR(dot(f.s, f.t), 0, 1e-5);
    EXPECT_NEAR(dot(f.s, f.n), 0, 1e-5);
    EXPECT_NEAR(length(f.s), 1, 1e-5);
    EXPECT_NEAR(length(f.t), 1, 1e-5);
    Vec3f v = normalize(Vec3f(0.3f, -0.2f, 0.9f));
    Vec3f back = f.toWorld(f.toLocal(v));
    EXPECT_NEAR(length(back - v), 0, 1e-5);
  }
}

}  // namespace
}  // namespace illum
