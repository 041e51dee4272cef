#include "scene/spectral.h"

#include <gtest/gtest.h>

#include <array>
#include <filesystem>

#include "scene/model.h"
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

// A one-nanometre spike has the chromaticity of its wavelength: CIE 1931 2-degree values from
// the standard's table, against the multi-lobe fit (Wyman, Sloan and Shirley 2013), whose error
// is below 0.01 in x and y at these wavelengths. Normalising each channel by its own integral
// (which a wrong set of matching functions would also pass) cannot hide a wrong curve here.
TEST(Spectral, MonochromaticSpikesHaveTheirCie1931Chromaticity) {
  const struct {
    int nm;
    double x, y;
  } lines[] = {{450, 0.1566, 0.0177},
               {500, 0.0082, 0.5384},
               {550, 0.3016, 0.6923},
               {600, 0.6270, 0.3725},
               {650, 0.7260, 0.2740}};
  for (const auto& l : lines) {
    Diagnostics d;
    const std::string text = std::to_string(l.nm - 1) + " 0\n" + std::to_string(l.nm) + " 1\n" +
                             std::to_string(l.nm + 1) + " 0\n";
    const Vec3f xyz = spectrumToXyz(parseRflText(text, "spike.rfl", d));
    const double sum = double(xyz.x) + double(xyz.y) + double(xyz.z);
    ASSERT_GT(sum, 0) << l.nm;
    EXPECT_NEAR(xyz.x / sum, l.x, 0.01) << l.nm << " nm";
    EXPECT_NEAR(xyz.y / sum, l.y, 0.01) << l.nm << " nm";
  }
}

using Mat3 = std::array<std::array<double, 3>, 3>;

Mat3 inverse(const Mat3& m) {
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  Mat3 inv{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) / det;
    }
  return inv;
}

Mat3 product(const Mat3& a, const Mat3& b) {
  Mat3 p{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) p[r][c] += a[r][k] * b[k][c];
  return p;
}

// The matrix entries themselves, derived here from published constants: Rec.709's primaries
// (0.64, 0.33), (0.30, 0.60), (0.15, 0.06) and D65's chromaticity (0.3127, 0.3290) give the
// XYZ(D65) -> RGB matrix; Bradford's cone response adapts from illuminant E to D65.
TEST(Spectral, XyzToRec709EntriesAreBradfordEToD65ThenTheRec709Matrix) {
  const double primaries[3][2] = {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}};
  const double wx = 0.3127, wy = 0.3290;
  const double white[3] = {wx / wy, 1.0, (1 - wx - wy) / wy};
  Mat3 p{};
  for (int c = 0; c < 3; ++c) {
    const double x = primaries[c][0], y = primaries[c][1];
    p[0][c] = x / y, p[1][c] = 1, p[2][c] = (1 - x - y) / y;
  }
  // Scale each primary so that RGB (1, 1, 1) is the white.
  const Mat3 pInv = inverse(p);
  Mat3 rgbToXyz = p;
  for (int c = 0; c < 3; ++c) {
    double scale = 0;
    for (int k = 0; k < 3; ++k) scale += pInv[c][k] * white[k];
    for (int r = 0; r < 3; ++r) rgbToXyz[r][c] *= scale;
  }
  const Mat3 bradford = {
      {{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};
  Mat3 gain{};
  for (int r = 0; r < 3; ++r) {
    double toWhite = 0, toE = 0;
    for (int c = 0; c < 3; ++c) toWhite += bradford[r][c] * white[c], toE += bradford[r][c];
    gain[r][r] = toWhite / toE;
  }
  const Mat3 adapt = product(inverse(bradford), product(gain, bradford));
  const Mat3 want = product(inverse(rgbToXyz), adapt);
  for (int c = 0; c < 3; ++c) {
    Vec3f unit(0.0f);
    unit[c] = 1;
    const Vec3f column = xyzToLinearRec709(unit);
    for (int r = 0; r < 3; ++r)
      EXPECT_NEAR(column[r], want[r][c], 2e-5) << "entry (" << r << ", " << c << ")";
  }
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
  testing::TempDir dir("rfl");
  dir.write("ident.rfl", "# identity\n300 1\n900 1\n");
  dir.write("half.rfl", "400 0.5\n700 0.5\n");
  dir.write("spike.rfl", "549 0\n550 1\n551 0\n");
  auto mtl =
      dir.write("m.mtl",
                "newmtl m\nKd spectral ident.rfl\nKa spectral half.rfl 2\n"
                "Ks spectral half.rfl\nTf spectral spike.rfl\nKe spectral missing.rfl 0.3\n");
  Diagnostics d;
  MtlLibrary lib = parseMtlFile(mtl, d);
  resolveMtlAssets(lib, {}, d);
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

const MtlMaterial& materialNamed(const Model& m, const std::string& name) {
  for (const MtlMaterial& mat : m.materials)
    if (mat.name == name) return mat;
  ADD_FAILURE() << "no material " << name;
  return m.materials.at(0);
}

// README, Security and §4.10: spectral files are found by the asset search (the MTL's folder,
// then the OBJ's) inside the allowed folders only, each read once, with one warning that says
// what happened.
TEST(Spectral, FilesAreReadOnceInsideTheAllowedFolders) {
  testing::TempDir dir("rfl-confined");
  const auto outside = dir.write("outside.rfl", "secret line\n400 1\n700 1\n");
  dir.write("scene/half.rfl", "400 0.5\n700 0.5\n");
  dir.write("scene/bad.rfl", "oops\n400 0.25\n700 0.25\n");
  dir.write("scene/mtls/m.mtl",
            "newmtl a\nKd spectral half.rfl\n"
            "newmtl b\nKd spectral ../outside.rfl\n"
            "newmtl c\nKd spectral bad.rfl\nKs spectral bad.rfl\n"
            "newmtl d\nKd spectral missing.rfl\nKs spectral missing.rfl\n"
            "newmtl e\nKd spectral " +
                outside.string() + "\n");
  const auto obj = dir.write("scene/s.obj",
                             "mtllib mtls/m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
                             "usemtl a\nf 1 2 3\nusemtl b\nf 1 2 3\nusemtl c\nf 1 2 3\n"
                             "usemtl d\nf 1 2 3\nusemtl e\nf 1 2 3\n");
  LoadOptions options;
  options.allowedRoots = {dir.path() / "scene"};
  Diagnostics d;
  Model model = loadModel(obj, options, d);
  const std::string all = test::allWarnings(d);
  expectNear(materialNamed(model, "a").Kd->rgb, Vec3f(0.5f), 1e-3f);
  EXPECT_EQ(test::countWarnings(d, 0, "half.rfl"), 0) << all;
  EXPECT_EQ(test::countWarnings(d, 0, "secret"), 0) << all;
  EXPECT_EQ(test::countWarnings(d, 4, "'../outside.rfl' lies outside the folders"), 1) << all;
  EXPECT_EQ(test::countWarnings(d, 12, "lies outside the folders"), 1) << all;
  expectNear(materialNamed(model, "b").Kd->rgb, Vec3f(1.0f), 1e-6f);
  EXPECT_EQ(test::countWarnings(d, 0, "unrecognised line"), 1) << all;
  expectNear(materialNamed(model, "c").Ks->rgb, Vec3f(0.25f), 1e-3f);
  EXPECT_EQ(test::countWarnings(d, 0, "missing.rfl"), 1) << all;
  EXPECT_EQ(test::countWarnings(d, 9, "spectral file 'missing.rfl' not found: grey 1 used"), 1)
      << all;
  EXPECT_EQ(d.warningCount(), 4u) << all;
}

// A spectral file that is empty, or a folder in its place, is one warning at the statement that
// names it (an empty file also said "no samples" at the file itself).
TEST(Spectral, AnEmptyOrUnreadableFileIsOneWarning) {
  testing::TempDir dir("rfl-empty");
  dir.write("empty.rfl", "# nothing\n");
  std::filesystem::create_directories(dir.path() / "folder.rfl");
  auto mtl = dir.write("m.mtl",
                       "newmtl m\nKd spectral empty.rfl 0.5\nKs spectral folder.rfl\n"
                       "newmtl n\nKd spectral empty.rfl\n");
  Diagnostics d;
  MtlLibrary lib = parseMtlFile(mtl, d);
  resolveMtlAssets(lib, {}, d);
  const std::string all = test::allWarnings(d);
  EXPECT_EQ(test::countWarnings(d, 2, "spectral file 'empty.rfl' has no usable samples: grey 0.5"),
            1)
      << all;
  EXPECT_EQ(test::countWarnings(d, 3, "is a directory, not a file): grey 1 used"), 1) << all;
  EXPECT_EQ(d.warningCount(), 2u) << all;
  expectNear(lib.materials.at(0).Kd->rgb, Vec3f(0.5f), 1e-6f);
  expectNear(lib.materials.at(0).Ks->rgb, Vec3f(1.0f), 1e-6f);
}

}  // namespace
}  // namespace illum
