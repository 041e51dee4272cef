#include "scene/spectral.h"

#include <gtest/gtest.h>

#include "scene/mtl_parser.h"
#include "scene_test_util.h"

namespace illum {
namespace {

void expectNear(Vec3f a, Vec3f b, float eps) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

TEST(Spectral, MatrixRowsSumToOne) {
  expectNear(xyzToLinearRec709(Vec3f(1.0f)), Vec3f(1.0f), 1e-6f);
}

TEST(Spectral, ParserSortsInterpolatesAndWarns) {
  Diagnostics d;
  SpectralCurve c = parseRflText(
      "# comment\n! another\n\n600 0.6\n400 0.2\n500 0.4\nn 1.5\nk 0.1\n500 0.9\n-10 1\nfoo\n",
      "x.rfl", d);
  ASSERT_EQ(c.wavelengths, (std::vector<float>{400, 500, 600}));
  EXPECT_EQ(c.values, (std::vector<float>{0.2f, 0.4f, 0.6f}));  // first of duplicates kept
  ASSERT_EQ(c.metadata.size(), 2u);
  EXPECT_EQ(c.metadata[0].first, "n");
  EXPECT_FLOAT_EQ(c.evaluate(450), 0.3f);
  EXPECT_FLOAT_EQ(c.evaluate(300), 0.2f);  // held end values
  EXPECT_FLOAT_EQ(c.evaluate(900), 0.6f);
  EXPECT_TRUE(test::hasWarning(d, 7, "metadata"));
  EXPECT_TRUE(test::hasWarning(d, 9, "duplicate"));
  EXPECT_TRUE(test::hasWarning(d, 10, "negative"));
  EXPECT_TRUE(test::hasWarning(d, 11, "unrecognised"));
}

TEST(Spectral, IdentityIsWhiteAndConstantIsGrey) {
  Diagnostics d;
  SpectralCurve ident = parseRflText("380 1.0\n780 1.0\n", "ident.rfl", d);
  expectNear(xyzToLinearRec709(spectrumToXyz(ident)), Vec3f(1.0f), 1e-3f);
  SpectralCurve half = parseRflText("400 0.5\n500 0.5\n700 0.5\n", "half.rfl", d);
  expectNear(xyzToLinearRec709(spectrumToXyz(half)), Vec3f(0.5f), 1e-3f);
  expectNear(xyzToLinearRec709(spectrumToXyz(half, 2.0f)), Vec3f(1.0f), 1e-3f);
  EXPECT_TRUE(d.empty());
}

TEST(Spectral, NarrowGreenSpikeIsGreenDominant) {
  Diagnostics d;
  SpectralCurve c = parseRflText("540 0\n549 0\n550 1\n551 0\n560 0\n", "spike.rfl", d);
  Vec3f rgb = xyzToLinearRec709(spectrumToXyz(c));
  EXPECT_GT(rgb.y, rgb.x);
  EXPECT_GT(rgb.y, rgb.z);
  EXPECT_LT(std::min(rgb.x, rgb.z), 0.0f);  // out of gamut before clamping
}

TEST(Spectral, MtlSpectralColoursResolvedFromFiles) {
  test::TempDir dir("rfl");
  dir.write("ident.rfl", "# identity\n300 1\n900 1\n");
  dir.write("half.rfl", "400 0.5\n700 0.5\n");
  dir.write("spike.rfl", "549 0\n550 1\n551 0\n");
  auto mtl =
      dir.write("m.mtl",
                "newmtl m\nKd spectral ident.rfl\nKa spectral half.rfl 2\n"
                "Ks spectral half.rfl\nTf spectral spike.rfl\nKe spectral missing.rfl 0.3\n");
  Diagnostics d;
  MtlLibrary lib = parseMtlFile(mtl, d);
  const MtlMaterial& m = lib.materials.at(0);
  expectNear(m.Kd->rgb, Vec3f(1.0f), 1e-3f);
  expectNear(m.Ka->rgb, Vec3f(1.0f), 1e-3f);
  expectNear(m.Ks->rgb, Vec3f(0.5f), 1e-3f);
  EXPECT_EQ(m.Kd->spectralPath, (dir.path() / "ident.rfl").string());
  EXPECT_GE(minComponent(m.Tf->rgb), 0.0f);
  EXPECT_TRUE(test::hasWarning(d, 5, "gamut"));
  EXPECT_TRUE(m.Ke->spectralPath.empty());
  expectNear(m.Ke->rgb, Vec3f(0.3f), 1e-6f);
  EXPECT_TRUE(test::hasWarning(d, 6, "not found"));
}

}  // namespace
}  // namespace illum
