// Scene files (docs/scene-file.md): parsing, defaults, validation and --set overrides.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "scene/scene_description.h"

namespace illum {
namespace {

namespace fs = std::filesystem;

class SceneFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("illum-scenefile-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& text, const std::string& name = "s.toml") {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // The message of the SceneFileError thrown by loading `text`, or "" if none.
  std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
      loadSceneDescription(write(text), overrides);
    } catch (const SceneFileError& e) {
      return e.what();
    }
    return {};
  }
  fs::path dir_;
};

const char* kFull = R"(obj = "model.obj"
[camera]
type = "orthographic"
from = [1.0, 2.0, 3.0]
to = [0, 1, 0]
up = [0, 0, 1]
fov = 55
height = 4.5
[render]
width = 320
height = 200
spp = 12
max_depth = 5
seed = 42
threads = 1
[environment]
map = "sky.exr"
intensity = 2.0
rotation = 90
[[light]]
type = "point"
position = [0, 1.9, 0]
color = [1, 0.5, 0.25]
intensity = 10
[[light]]
type = "spot"
position = [0, 2, 0]
to = [0, 0, 0]
cone_angle = 20
cone_falloff = 4
[[light]]
type = "quad"
corner = [0, 1, 0]
edge1 = [1, 0, 0]
edge2 = [0, 0, 1]
two_sided = true
[output]
file = "out/frame.exr"
preview = "frame.png"
)";

TEST_F(SceneFile, ReadsEveryKey) {
  SceneDescription d = loadSceneDescription(write(kFull), {});
  EXPECT_EQ(d.objPath, dir_ / "model.obj");
  EXPECT_EQ(d.sceneFile, dir_ / "s.toml");
  EXPECT_EQ(d.camera.type, "orthographic");
  ASSERT_TRUE(d.camera.from && d.camera.to && d.camera.height);
  EXPECT_EQ(*d.camera.from, Vec3f(1, 2, 3));
  EXPECT_EQ(*d.camera.to, Vec3f(0, 1, 0));
  EXPECT_EQ(d.camera.up, Vec3f(0, 0, 1));
  EXPECT_FLOAT_EQ(d.camera.fov, 55);
  EXPECT_FLOAT_EQ(*d.camera.height, 4.5f);
  EXPECT_EQ(d.render.width, 320);
  EXPECT_EQ(d.render.height, 200);
  EXPECT_EQ(d.render.spp, 12);
  EXPECT_EQ(d.render.maxDepth, 5);
  EXPECT_EQ(d.render.seed, 42u);
  EXPECT_EQ(d.render.threads, 1);
  EXPECT_TRUE(d.environment.given);
  EXPECT_EQ(d.environment.map, dir_ / "sky.exr");
  EXPECT_FLOAT_EQ(d.environment.intensity, 2);
  EXPECT_FLOAT_EQ(d.environment.rotation, 90);
  ASSERT_EQ(d.lights.size(), 3u);
  EXPECT_EQ(d.lights[0].type, LightType::Point);
  EXPECT_EQ(d.lights[0].color, Vec3f(1, 0.5f, 0.25f));
  EXPECT_FLOAT_EQ(d.lights[0].intensity, 10);
  EXPECT_EQ(d.lights[1].type, LightType::Spot);
  EXPECT_NEAR(d.lights[1].direction.y, -1, 1e-6);  // from `to`
  EXPECT_FLOAT_EQ(d.lights[1].coneAngle, 20);
  EXPECT_FLOAT_EQ(d.lights[1].coneFalloff, 4);
  EXPECT_EQ(d.lights[2].type, LightType::Quad);
  EXPECT_TRUE(d.lights[2].twoSided);
  EXPECT_EQ(d.output.file, dir_ / "out/frame.exr");
  EXPECT_EQ(d.output.preview, dir_ / "frame.png");
}

// [lookdev] material = "lib.mtl:name": the library ends at the first ".mtl:", so names may hold
// ':' (Maya namespaces); they were split at the last ':' ("cannot read 'ns.mtl:char'").
TEST_F(SceneFile, LookdevMaterialNamesMayHoldColons) {
  const SceneDescription d =
      loadSceneDescription(write("[lookdev]\nmaterial = \"lib/ns.MTL:char:skin\"\n"), {});
  EXPECT_EQ(d.lookdev.library.filename(), "ns.MTL");
  EXPECT_EQ(d.lookdev.material, "char:skin");
  const SceneDescription other =
      loadSceneDescription(write("[lookdev]\nmaterial = \"lib/materials:red\"\n"), {});
  EXPECT_EQ(other.lookdev.library.filename(), "materials");
  EXPECT_EQ(other.lookdev.material, "red");
}

TEST_F(SceneFile, DefaultsWhenSectionsAreMissing) {
  SceneDescription d = loadSceneDescription(write("obj = \"m.obj\"\n"), {});
  EXPECT_EQ(d.camera.type, "perspective");
  EXPECT_FALSE(d.camera.from.has_value());
  EXPECT_FALSE(d.camera.to.has_value());
  EXPECT_FLOAT_EQ(d.camera.fov, 40);
  EXPECT_EQ(d.render.width, 512);
  EXPECT_EQ(d.render.height, 512);
  EXPECT_EQ(d.render.spp, 64);
  EXPECT_EQ(d.render.maxDepth, 16);
  EXPECT_EQ(d.render.seed, 0u);
  EXPECT_FALSE(d.environment.given);
  EXPECT_TRUE(d.lights.empty());
  EXPECT_TRUE(d.output.file.empty());
}

TEST_F(SceneFile, BareObjIsASceneOfItsOwn) {
  std::ofstream(dir_ / "m.obj") << "v 0 0 0\n";
  SceneDescription d = loadSceneDescription(dir_ / "m.obj", {"render.spp=3", "camera.fov=25"});
  EXPECT_EQ(d.objPath, dir_ / "m.obj");
  EXPECT_TRUE(d.sceneFile.empty());
  EXPECT_EQ(d.render.spp, 3);
  EXPECT_FLOAT_EQ(d.camera.fov, 25);
}

TEST_F(SceneFile, RejectsUnknownKeysWithTheirLine) {
  std::string e = errorOf("obj = \"m.obj\"\n[render]\nspp = 4\nsamples = 9\n");
  EXPECT_NE(e.find("s.toml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("render.samples"), std::string::npos) << e;
  EXPECT_NE(errorOf("obj = \"m.obj\"\ncolour = 1\n").find("colour"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m.obj\"\n[camera]\nzoom = 2\n").find("camera.zoom"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m.obj\"\n[[light]]\ntype = \"point\"\nradius = 1\n").find("radius"),
            std::string::npos);
}

// A float where an integer belongs, beyond int64's range: converting it was undefined
// behaviour (found by fuzz_scene_file); it is the same error as any other float.
TEST_F(SceneFile, AHugeFloatWhereAnIntegerBelongsIsRejected) {
  for (const char* value : {"4e40", "-4e40", "1e19", "inf", "nan"}) {
    const std::string e = errorOf(std::string("obj = \"m\"\n[render]\nwidth = ") + value + "\n");
    EXPECT_NE(e.find("s.toml:3"), std::string::npos) << value << ": " << e;
    EXPECT_NE(e.find("'render.width' must be an integer"), std::string::npos) << value << ": " << e;
  }
}

TEST_F(SceneFile, RejectsBadValues) {
  EXPECT_NE(errorOf("[render]\nspp = 4\n").find("missing 'obj'"), std::string::npos);
  EXPECT_NE(errorOf("obj = 3\n").find("must be a string"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[render]\nspp = \"many\"\n").find("render.spp"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[render]\nwidth = 0\n").find("out of range"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[render]\nspp = 2.5\n").find("integer"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[render]\nwidth = 30000\nheight = 30000\n").find("too many"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[camera]\nfov = 200\n").find("camera.fov"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[camera]\ntype = \"fisheye\"\n").find("fisheye"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[camera]\nfrom = [1, 2]\n").find("three numbers"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[camera]\nfrom = [nan, 0, 0]\n").find("finite"),
            std::string::npos);
  EXPECT_NE(
      errorOf("obj = \"m\"\n[environment]\ncolor = [1,1,1]\nmap = \"a.exr\"\n").find("not both"),
      std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[[light]]\ntype = \"laser\"\n").find("laser"), std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[[light]]\nposition = [0, 0, 0]\n").find("missing 'type'"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[[light]]\ntype = \"quad\"\nedge1 = [1, 0, 0]\nedge2 = [2, 0, "
                    "0]\n")
                .find("area"),
            std::string::npos);
  EXPECT_NE(errorOf("obj = \"m\"\n[[light]]\ntype = \"point\"\nintensity = -1\n").find(">= 0"),
            std::string::npos);
  std::string syntax = errorOf("obj = \"m\"\n[render\nspp = 1\n");
  EXPECT_NE(syntax.find("s.toml:2"), std::string::npos) << syntax;
  std::string missing;
  try {
    loadSceneDescription(dir_ / "nope.toml", {});
  } catch (const SceneFileError& e) {
    missing = e.what();
  }
  EXPECT_NE(missing.find("nope.toml"), std::string::npos);
  // Why a scene file cannot be opened: a directory, a symbolic link loop.
  std::filesystem::create_directories(dir_ / "d.toml");
  std::filesystem::create_symlink(dir_ / "loop2.toml", dir_ / "loop1.toml");
  std::filesystem::create_symlink(dir_ / "loop1.toml", dir_ / "loop2.toml");
  for (const auto& [name, why] : {std::pair<const char*, const char*>{"d.toml", "a directory"},
                                  {"loop1.toml", "symbolic links"},
                                  {"nope.toml", "no such file"}}) {
    std::string e;
    try {
      loadSceneDescription(dir_ / name, {});
    } catch (const SceneFileError& error) {
      e = error.what();
    }
    EXPECT_NE(e.find(std::string("cannot open scene file: ")), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << e;
  }
}

// Errors about a value are at the line of the key that gave it, not the table's header; and
// combinations that would be ignored silently are refused.
TEST_F(SceneFile, ErrorsNameTheLineOfTheValue) {
  std::string e = errorOf(
      "obj = \"m\"\n[[light]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\n\n"
      "direction = [0.0, 0.0, 0.0]\n");
  EXPECT_NE(e.find("s.toml:6: light[0]: direction must not be zero"), std::string::npos) << e;
  e = errorOf(
      "obj = \"m\"\n[[light]]\ntype = \"quad\"\nedge1 = [1.0, 0.0, 0.0]\n\nedge2 = [2.0, 0.0, "
      "0.0]\n");
  EXPECT_NE(e.find("s.toml:6:"), std::string::npos) << e;
  // An up along the view: the image's rotation is undefined (it was replaced silently).
  e = errorOf(
      "obj = \"m\"\n[camera]\nfrom = [0.0, 1.0, 3.0]\nto = [0.0, 1.0, 0.0]\nup = [0.0, 0.0, "
      "1.0]\n");
  EXPECT_NE(e.find("s.toml:5: camera.up is parallel to the view direction"), std::string::npos)
      << e;
  EXPECT_EQ(errorOf("obj = \"m\"\n[camera]\nfrom = [0.0, 1.0, 3.0]\nto = [0.0, 1.0, 0.0]\nup = "
                    "[0.0, 1.0, 0.0]\n"),
            "");
  // An automatic view with a placed camera: the view was ignored.
  e = errorOf("obj = \"m\"\n[camera]\nfrom = [0.0, 1.0, 3.0]\n", {"camera.view=top"});
  EXPECT_NE(e.find("camera.view chooses an automatic camera"), std::string::npos) << e;
  // Empty file names fall back to no default.
  e = errorOf("obj = \"m\"\n[output]\nfile = \"\"\n");
  EXPECT_NE(e.find("s.toml:3: 'output.file' is empty"), std::string::npos) << e;
  // The keys naming files keep their lines for later messages (the render's, the loader's).
  const SceneDescription d = loadSceneDescription(
      write("obj = \"m.obj\"\n[environment]\nmap = \"sky.exr\"\n[output]\naovs = [\"albedo\"]\n"),
      {});
  EXPECT_EQ(d.objAt.prefix(), (dir_ / "s.toml").string() + ":1: ");
  EXPECT_EQ(d.environment.mapAt.line, 3);
  EXPECT_EQ(d.output.aovsAt.line, 5);
  const SceneDescription set =
      loadSceneDescription(write("obj = \"m.obj\"\n"), {"environment.map=\"sky.exr\""});
  EXPECT_EQ(set.environment.mapAt.prefix(), "") << "a --set value has no line";
}

TEST_F(SceneFile, OverridesSetAnyKey) {
  auto p = write(kFull);
  SceneDescription d = loadSceneDescription(
      p, {"render.spp=16", "camera.fov=30", "camera.from=[4, 5, 6]", "output.file=other.exr",
          "light.0.intensity=5", "light.3.type=\"directional\"", "environment.rotation=-45",
          "camera.type=perspective"});
  EXPECT_EQ(d.render.spp, 16);
  EXPECT_FLOAT_EQ(d.camera.fov, 30);
  EXPECT_EQ(*d.camera.from, Vec3f(4, 5, 6));
  EXPECT_EQ(d.output.file, dir_ / "other.exr");  // a bare word is a string
  EXPECT_FLOAT_EQ(d.lights[0].intensity, 5);
  ASSERT_EQ(d.lights.size(), 4u);
  EXPECT_EQ(d.lights[3].type, LightType::Directional);
  EXPECT_FLOAT_EQ(d.environment.rotation, -45);
  EXPECT_EQ(d.camera.type, "perspective");
  // Overrides may create sections the file does not have.
  SceneDescription e = loadSceneDescription(write("obj = \"m.obj\"\n", "t.toml"),
                                            {"environment.color=[0.5, 0.5, 0.5]"});
  EXPECT_TRUE(e.environment.given);
  EXPECT_EQ(*e.environment.color, Vec3f(0.5f));
}

TEST_F(SceneFile, MalformedOverridesAreUsageErrors) {
  auto p = write("obj = \"m.obj\"\n[render]\nspp = 4\n");
  EXPECT_THROW(loadSceneDescription(p, {"noequals"}), OverrideError);
  EXPECT_THROW(loadSceneDescription(p, {"=3"}), OverrideError);
  EXPECT_THROW(loadSceneDescription(p, {"render..spp=3"}), OverrideError);
  EXPECT_THROW(loadSceneDescription(p, {"render.spp.x=1"}), OverrideError);
  EXPECT_THROW(loadSceneDescription(p, {"light.5.type=point"}), OverrideError);
  // Well-formed but invalid: reported like a scene-file error naming the key.
  EXPECT_THROW(loadSceneDescription(p, {"render.spp=0"}), SceneFileError);
  EXPECT_THROW(loadSceneDescription(p, {"render.bogus=1"}), SceneFileError);
}

}  // namespace
}  // namespace illum
