#include "color/ocio_config.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/srgb.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
namespace OCIO = OCIO_NAMESPACE;

namespace illum {
namespace {

const fs::path kShippedConfig = fs::path(ILLUM_SOURCE_DIR) / "config/ocio/config.ocio";

// Sets or unsets $OCIO for one test and restores the previous value.
class ScopedOcioEnv {
 public:
  explicit ScopedOcioEnv(const char* value) {
    if (const char* old = std::getenv("OCIO")) old_ = old;
    if (value)
      setenv("OCIO", value, 1);
    else
      unsetenv("OCIO");
  }
  ~ScopedOcioEnv() {
    if (old_)
      setenv("OCIO", old_->c_str(), 1);
    else
      unsetenv("OCIO");
  }

 private:
  std::optional<std::string> old_;
};

class OcioConfig : public ::testing::Test {
 protected:
  const fs::path& dir() const { return dir_.path(); }

 private:
  testing::TempDir dir_{"ocio"};
};

TEST(ShippedConfig, ValidatesAndHasTheRoles) {
  ColorConfig cfg = loadColorConfig(kShippedConfig);
  ASSERT_TRUE(cfg.config);
  EXPECT_NO_THROW(cfg.config->validate());
  EXPECT_EQ(cfg.workingSpace, "Linear Rec.709 (sRGB)");
  EXPECT_EQ(cfg.source, kShippedConfig.string());
  const std::pair<const char*, const char*> roles[] = {
      {"scene_linear", "Linear Rec.709 (sRGB)"},  {"reference", "Linear Rec.709 (sRGB)"},
      {"default", "Linear Rec.709 (sRGB)"},       {"data", "Raw"},
      {"texture_paint", "sRGB - Texture"},        {"color_picking", "sRGB - Texture"},
      {"cie_xyz_d65_interchange", "CIE-XYZ-D65"},
  };
  for (const auto& [role, space] : roles) {
    EXPECT_TRUE(cfg.config->hasRole(role)) << role;
    auto cs = cfg.config->getColorSpace(role);
    ASSERT_TRUE(cs) << role;
    EXPECT_STREQ(cs->getName(), space) << role;
  }
  EXPECT_TRUE(isDataColorSpace(cfg, "Raw"));
  EXPECT_TRUE(isDataColorSpace(cfg, "data"));
  EXPECT_FALSE(isDataColorSpace(cfg, "sRGB - Texture"));
  EXPECT_STREQ(cfg.config->getDefaultDisplay(), "sRGB");
  EXPECT_STREQ(cfg.config->getDefaultView("sRGB"), "Standard");
  EXPECT_EQ(cfg.config->getNumViews("sRGB"), 2);
}

TEST(ShippedConfig, SrgbTextureDecodesWithThePiecewiseCurve) {
  ColorConfig cfg = loadColorConfig(kShippedConfig);
  ColorProcessor toLinear = getProcessor(cfg, "sRGB - Texture", "scene_linear");
  ColorProcessor toSrgb = getProcessor(cfg, "scene_linear", "srgb_tx");  // alias works too
  for (float v : {0.0f, 0.01f, 0.04045f, 0.1f, 0.5f, 0.7354f, 0.9f, 1.0f}) {
    float rgb[3] = {v, v, v};
    toLinear.applyRGB(rgb);
    EXPECT_NEAR(rgb[0], srgbToLinear(v), 2e-5f) << v;
    toSrgb.applyRGB(rgb);
    EXPECT_NEAR(rgb[0], v, 2e-5f) << v;
  }
  EXPECT_NEAR(linearToSrgb(0.5f), 0.735357f, 1e-5f);
  EXPECT_NEAR(srgbToLinear(linearToSrgb(0.2f)), 0.2f, 1e-6f);
  EXPECT_FLOAT_EQ(srgbToLinear(0.04f), 0.04f / 12.92f);
}

TEST(ShippedConfig, XyzAndDataAndDisplayTransforms) {
  ColorConfig cfg = loadColorConfig(kShippedConfig);
  float white[3] = {1, 1, 1};
  getProcessor(cfg, "scene_linear", "cie_xyz_d65_interchange").applyRGB(white);
  EXPECT_NEAR(white[0], 0.95046f, 1e-4f);  // D65 white point
  EXPECT_NEAR(white[1], 1.0f, 1e-4f);
  EXPECT_NEAR(white[2], 1.08906f, 1e-4f);

  EXPECT_TRUE(getProcessor(cfg, "sRGB - Texture", "data").isNoOp());  // data is never converted

  ColorProcessor standard = getDisplayProcessor(cfg, cfg.workingSpace);
  float px[4 * 4] = {0.5f, 2.0f, -1.0f, 0.25f, 0, 0, 0, 1, 1, 1, 1, 0, 100, 0.0031308f, 0, 1};
  standard.apply(px, 4, 4);
  EXPECT_NEAR(px[0], 0.735357f, 2e-5f);
  EXPECT_FLOAT_EQ(px[1], 1.0f);  // clamped
  EXPECT_FLOAT_EQ(px[2], 0.0f);
  EXPECT_FLOAT_EQ(px[3], 0.25f);  // alpha untouched
  EXPECT_FLOAT_EQ(px[12], 1.0f);
  EXPECT_NEAR(px[13], 0.04045f, 1e-4f);

  EXPECT_TRUE(getDisplayProcessor(cfg, cfg.workingSpace, "sRGB", "Raw").isNoOp());
}

TEST(ShippedConfig, FileRulesPickTheTextureSpace) {
  ColorConfig cfg = loadColorConfig(kShippedConfig);
  EXPECT_EQ(colorSpaceForFile(cfg, "tex/albedo.png"), "sRGB - Texture");
  EXPECT_EQ(colorSpaceForFile(cfg, "tex/albedo.JPG"), "sRGB - Texture");
  EXPECT_EQ(colorSpaceForFile(cfg, "tex/albedo.jpeg"), "sRGB - Texture");
  EXPECT_EQ(colorSpaceForFile(cfg, "tex/sky.exr"), "Linear Rec.709 (sRGB)");
  EXPECT_EQ(colorSpaceForFile(cfg, "tex/sky.hdr"), "Linear Rec.709 (sRGB)");
}

TEST(ShippedConfig, UnknownNamesAreErrorsListingTheKnownOnes) {
  ColorConfig cfg = loadColorConfig(kShippedConfig);
  try {
    getProcessor(cfg, "ACEScg", "scene_linear");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("ACEScg"), std::string::npos) << m;
    EXPECT_NE(m.find("sRGB - Texture"), std::string::npos) << m;
  }
  EXPECT_THROW(getDisplayProcessor(cfg, cfg.workingSpace, "P3"), std::runtime_error);
  EXPECT_THROW(getDisplayProcessor(cfg, cfg.workingSpace, "sRGB", "AgX"), std::runtime_error);
}

TEST_F(OcioConfig, OcioEnvironmentVariableWins) {
  fs::path copy = dir() / "my config.ocio";
  fs::copy_file(kShippedConfig, copy);
  ScopedOcioEnv env(copy.c_str());
  ColorConfig cfg = selectColorConfig();
  EXPECT_EQ(cfg.source, "$OCIO=" + copy.string());
  EXPECT_EQ(cfg.workingSpace, "Linear Rec.709 (sRGB)");
}

TEST_F(OcioConfig, BrokenOcioIsAnErrorNotAFallback) {
  fs::path bad = dir() / "bad.ocio";
  std::ofstream(bad) << "ocio_profile_version: 2\nroles: {scene_linear: nowhere}\n";
  {
    ScopedOcioEnv env(bad.c_str());
    try {
      selectColorConfig();
      FAIL() << "expected an exception";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
  ScopedOcioEnv missing((dir() / "missing.ocio").c_str());
  EXPECT_THROW(selectColorConfig(), std::runtime_error);
}

TEST_F(OcioConfig, ConfigWithoutSceneLinearIsRejected) {
  fs::path noLinear = dir() / "nolinear.ocio";
  std::ofstream(noLinear) << "ocio_profile_version: 2\n"
                             "roles: {default: Raw}\n"
                             "file_rules:\n  - !<Rule> {name: Default, colorspace: default}\n"
                             "displays: {sRGB: [!<View> {name: Raw, colorspace: Raw}]}\n"
                             "colorspaces:\n  - !<ColorSpace> {name: Raw, isdata: true}\n";
  try {
    loadColorConfig(noLinear);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("scene_linear"), std::string::npos) << e.what();
  }
}

TEST(ConfigSelection, EmptyOcioFallsBackToTheShippedConfig) {
  ScopedOcioEnv env("");
  ColorConfig cfg = selectColorConfig();
  // Not installed in tests, so the source-tree config (compiled-in path) is used.
  EXPECT_EQ(fs::path(cfg.source), kShippedConfig);
  auto paths = defaultColorConfigPaths();
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0].filename(), "config.ocio");
  EXPECT_NE(paths[0].string().find("share/illum/ocio"), std::string::npos) << paths[0];
  EXPECT_EQ(paths[1], kShippedConfig);
}

TEST(ConfigSelection, ProcessConfigIsCachedAndUsable) {
  const ColorConfig& a = colorConfig();
  const ColorConfig& b = colorConfig();
  EXPECT_EQ(&a, &b);
  ASSERT_TRUE(a.config);
  EXPECT_FALSE(a.workingSpace.empty());
  EXPECT_TRUE(getProcessor("scene_linear", "scene_linear").isNoOp());
}

// The executable names the working space without OCIO (color/config_file.h): it must agree with
// OCIO whenever it answers, and leave anything unusual to OCIO.
TEST(ConfigText, SceneLinearAgreesWithOcio) {
  std::ifstream in(kShippedConfig);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(sceneLinearFromConfigText(text.str()), loadColorConfig(kShippedConfig).workingSpace);

  const std::string base =
      "ocio_profile_version: 2.1\nroles:\n  # the working space\n  scene_linear: {}\n"
      "  data: Raw\ncolorspaces:\n  - !<ColorSpace>\n    name: {}\n  - !<ColorSpace>\n"
      "    name: Raw\n";
  auto config = [&](const std::string& role, const std::string& name) {
    return fmt::format(fmt::runtime(base), role, name);
  };
  EXPECT_EQ(sceneLinearFromConfigText(config("lin # comment", "lin")), "lin");
  EXPECT_EQ(sceneLinearFromConfigText(config("\"ACES - ACEScg\"", "ACES - ACEScg")),
            "ACES - ACEScg");
  EXPECT_EQ(sceneLinearFromConfigText(config("'lin'", "\"lin\"")), "lin");
  // An alias, a name no colour space has, or no profile line: ask OCIO.
  EXPECT_EQ(sceneLinearFromConfigText(config("lin_alias", "lin")), std::nullopt);
  EXPECT_EQ(sceneLinearFromConfigText(config("\"esc\\\"aped\"", "esc\"aped")), std::nullopt);
  EXPECT_EQ(sceneLinearFromConfigText("roles:\n  scene_linear: lin\n"), std::nullopt);
  EXPECT_EQ(sceneLinearFromConfigText(""), std::nullopt);
}

}  // namespace
}  // namespace illum
