#include <gtest/gtest.h>

#include "scene/model.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::hasWarning;

const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

TEST(ModelLoader, LibrarySearchOrderFirstDefinitionWins) {
  testing::TempDir dir("lib-order");
  dir.write("a.mtl", "newmtl red\nKd 1 0 0\n");
  dir.write("b.mtl", "newmtl red\nKd 0 0 1\nnewmtl green\nKd 0 1 0\n");
  auto obj = dir.write("s.obj", std::string("mtllib a.mtl\nmtllib b.mtl\n") + kTri +
                                    "f 1 2 3\nusemtl red\nf 1 2 3\nusemtl green\nf 1 2 3\n"
                                    "usemtl nothere\nf 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  ASSERT_EQ(m.libraries.size(), 2u);
  ASSERT_EQ(m.materials.size(), 3u);
  EXPECT_EQ(m.materials[0].name, "(default)");
  EXPECT_FALSE(m.materials[0].Kd.has_value());
  EXPECT_EQ(m.materials[1].name, "red");
  EXPECT_EQ(m.materials[1].Kd->rgb, Vec3f(1, 0, 0));
  EXPECT_EQ(m.materials[2].name, "green");
  EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{0, 1, 2, 0}));
  EXPECT_TRUE(hasWarning(d, 11, "'nothere' is not defined"));
  EXPECT_TRUE(hasWarning(d, 0, "also defined"));
  EXPECT_EQ(m.mesh.triangleCount(), 4u);
  EXPECT_EQ(m.bounds.hi, Vec3f(1, 1, 0));
}

// LoadOptions::implicitLibrary (the blender policy): `<OBJ stem>.mtl` beside the OBJ is a
// library after the mtllib ones, as Blender 3.4's importer loads it; loaded once if mtllib
// names it too, and never otherwise.
TEST(ModelLoader, TheImplicitLibraryIsTheMtlNamedAfterTheObj) {
  testing::TempDir dir("lib-implicit");
  dir.write("thing.mtl", "newmtl red\nKd 1 0 0\n");
  dir.write("other.mtl", "newmtl blue\nKd 0 0 1\n");
  const auto obj = dir.write("thing.obj", std::string(kTri) + "usemtl red\nf 1 2 3\n");
  LoadOptions implicit;
  implicit.implicitLibrary = true;
  {
    Diagnostics d;
    Model m = loadModel(obj, {}, d);
    EXPECT_TRUE(m.libraries.empty());
    EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{0}));
    EXPECT_TRUE(hasWarning(d, 4, "'red' is not defined"));
  }
  {
    Diagnostics d;
    Model m = loadModel(obj, implicit, d);
    ASSERT_EQ(m.libraries.size(), 1u);
    ASSERT_EQ(m.materials.size(), 2u);
    EXPECT_EQ(m.materials[1].Kd->rgb, Vec3f(1, 0, 0));
    EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{1}));
  }
  {
    // Named by mtllib as well (after another library): loaded once, in mtllib order.
    Diagnostics d;
    Model m = loadModel(dir.write("thing.obj", std::string("mtllib other.mtl thing.mtl\n") + kTri +
                                                   "usemtl red\nf 1 2 3\n"),
                        implicit, d);
    EXPECT_EQ(m.libraries.size(), 2u);
  }
}

// A file whose lines end in CR alone (classic Mac OS) is a load error that says how to
// convert it: read with LF line ends it was one line of 15 "vertex" values and no face
// (hostile-input hunt, m6). CR LF files load as ever.
TEST(ModelLoader, CrOnlyLineEndsAreALoadErrorThatSaysHowToConvert) {
  testing::TempDir dir("cr-lines");
  const auto cr = dir.write("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r");
  Diagnostics d;
  try {
    loadModel(cr, {}, d);
    ADD_FAILURE() << "no error";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("ends its lines with CR alone"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("tr '\\r' '\\n'"), std::string::npos) << e.what();
  }
  const auto crlf = dir.write("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n");
  EXPECT_EQ(loadModel(crlf, {}, d).mesh.triangleCount(), 1u);
  // One CR in a file of one line is not taken for a line end.
  const auto one = dir.write("one.obj", "# a comment\r");
  EXPECT_NO_THROW(loadModel(one, {}, d));
}

// Names resolve through one table of the libraries' definitions: each used name takes the
// first library (in mtllib order) that defines it, the first definition within that library,
// and every later library that defines it again gets one warning at its definition. The
// library each material came from is what libraryPathOf says.
TEST(ModelLoader, ManyLibrariesResolveEachNameToItsFirstDefinition) {
  testing::TempDir dir("lib-table");
  std::string a, b, c, obj = "mtllib a.mtl b.mtl\nmtllib c.mtl\n" + std::string(kTri);
  for (int i = 0; i < 300; ++i) {
    a += "newmtl m" + std::to_string(i) + "\nKd 0." + std::to_string(i % 10) + " 0 0\n";
    if (i % 3 == 0) b += "newmtl m" + std::to_string(i) + "\nKd 0 1 0\n";
  }
  b += "newmtl onlyb\nKd 0 0.5 0\nnewmtl twice\nKd 0 0 0.25\nnewmtl twice\nKd 0 0 0.75\n";
  c = "newmtl twice\nKd 1 1 1\nnewmtl m3\nKd 1 1 1\nnewmtl onlyc\nKd 0 0 0.5\n";
  dir.write("a.mtl", a);
  dir.write("b.mtl", b);
  dir.write("c.mtl", c);
  for (const char* name : {"m299", "onlyc", "twice", "m3", "onlyb", "nowhere", "m7"})
    obj += std::string("usemtl ") + name + "\nf 1 2 3\n";
  Diagnostics d;
  Model m = loadModel(dir.write("s.obj", obj), {}, d);
  ASSERT_EQ(m.materials.size(), 7u);  // the default and six found
  const std::vector<std::string> names = {"(default)", "m299",  "onlyc", "twice",
                                          "m3",        "onlyb", "m7"};
  const std::vector<std::string> from = {"", "a.mtl", "c.mtl", "b.mtl", "a.mtl", "b.mtl", "a.mtl"};
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(m.materials[i].name, names[i]);
    const std::string lib = libraryPathOf(m, m.materials[i]);
    EXPECT_EQ(lib.empty() ? "" : std::filesystem::path(lib).filename().string(), from[i])
        << names[i];
  }
  EXPECT_EQ(m.materials[1].Kd->rgb, Vec3f(0.9f, 0, 0));
  EXPECT_EQ(m.materials[3].Kd->rgb, Vec3f(0, 0, 0.25f));  // b's first of its two
  EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{1, 2, 3, 4, 5, 0, 6}));
  EXPECT_TRUE(hasWarning(d, 0, "'nowhere' is not defined"));
  // "twice" again in c (line 1) and m3 in b (line 3) and in c (line 3): one warning each.
  EXPECT_EQ(test::countWarnings(d, 0, "is also defined in"), 3) << test::allWarnings(d);
  EXPECT_EQ(test::countWarnings(d, 1, "'twice' is also defined in"), 1) << test::allWarnings(d);
  EXPECT_EQ(test::countWarnings(d, 3, "'m3' is also defined in"), 2) << test::allWarnings(d);
}

TEST(ModelLoader, MissingLibraryWarnsAndRenderGoesOn) {
  testing::TempDir dir("lib-missing");
  auto obj = dir.write("s.obj", std::string("mtllib gone.mtl\nusemtl x\n") + kTri + "f 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  EXPECT_TRUE(m.libraries.empty());
  EXPECT_TRUE(hasWarning(d, 1, "'gone.mtl' not found"));
  EXPECT_TRUE(hasWarning(d, 2, "'x' is not defined"));
  EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{0}));
}

TEST(ModelLoader, MissingObjThrows) {
  Diagnostics d;
  EXPECT_THROW(loadModel("/nonexistent/dir/none.obj", {}, d), LoadError);
}

TEST(ModelLoader, LibraryNamesWithSpacesSearchPathsAndCase) {
  testing::TempDir dir("lib-names");
  dir.write("my lib.mtl", "newmtl a\nKd 1 1 1\n");
  dir.write("sub/Other.MTL", "newmtl b\nKd 1 1 1\n");
  dir.write("extra/third.mtl", "newmtl c\nKd 1 1 1\n");
  auto obj =
      dir.write("s.obj", std::string("mtllib my lib.mtl\nmtllib SUB/other.mtl\n"
                                     "mtllib C:\\work\\third.mtl\n") +
                             kTri + "usemtl a\nf 1 2 3\nusemtl b\nf 1 2 3\nusemtl c\nf 1 2 3\n");
  Diagnostics d;
  LoadOptions opt;
  opt.searchPaths = {dir.path() / "extra"};
  Model m = loadModel(obj, opt, d);
  ASSERT_EQ(m.libraries.size(), 3u);
  EXPECT_EQ(m.mesh.materialIds, (std::vector<uint32_t>{1, 2, 3}));
  EXPECT_EQ(d.warningCount(), 0u) << d.all().front().message;
  // Two files that differ only in case: the case-insensitive fallback takes the first in
  // sorted order, whatever order the folder lists them in (one index per folder and load).
  dir.write("Pick.mtl", "newmtl p\nKd 1 0 0\n");
  dir.write("PICK.mtl", "newmtl p\nKd 0 1 0\n");
  Diagnostics d2;
  Model picked = loadModel(
      dir.write("p.obj", std::string("mtllib pick.mtl\n") + kTri + "usemtl p\nf 1 2 3\n"), {}, d2);
  ASSERT_EQ(picked.libraries.size(), 1u);
  EXPECT_EQ(std::filesystem::path(picked.libraries[0].path).filename(), "PICK.mtl");
}

TEST(ModelLoader, TexturePathsResolved) {
  testing::TempDir dir("tex");
  dir.write("mtl/tex#1.png", "x");
  dir.write("mtl/wood.png", "x");
  dir.write("objdir.png", "x");
  dir.write("mtl/m.mtl",
            "newmtl m\nmap_Kd tex#1.png\nmap_Ka wood.mpc\nmap_Ks objdir.png\n"
            "bump /Users/someone/Textures/WOOD.png\nmap_d none.png\nmap_Ns none.png\n");
  auto obj = dir.write("s.obj", std::string("mtllib mtl/m.mtl\nusemtl m\n") + kTri + "f 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  ASSERT_EQ(m.materials.size(), 2u);
  const MtlMaterial& mat = m.materials[1];
  EXPECT_EQ(mat.map_Kd->resolvedPath, (dir.path() / "mtl/tex#1.png").string());
  EXPECT_EQ(mat.map_Ka->resolvedPath, (dir.path() / "mtl/wood.png").string());
  EXPECT_EQ(mat.map_Ks->resolvedPath, (dir.path() / "objdir.png").string());
  EXPECT_EQ(mat.bump->resolvedPath, (dir.path() / "mtl/wood.png").string());
  EXPECT_TRUE(mat.map_d->resolvedPath.empty());
  EXPECT_EQ(test::countWarnings(d, 0, "'none.png'"), 1);  // one warning per file
  // The image used for the Wavefront file is said at its line (§2.6 RI: with a warning).
  EXPECT_TRUE(test::hasWarning(d, 3,
                               "texture 'wood.mpc' is a Wavefront texture file, which cannot be "
                               "read: 'wood.png' (same base name) is used instead"))
      << test::allWarnings(d);
}

// Compiled procedural textures (.cxc .cxs .cxb) are Wavefront files too: a same-name image, or
// a warning that says why the map is ignored (it said only "not found").
TEST(ModelLoader, CompiledProceduralTexturesAreWavefrontFiles) {
  testing::TempDir dir("cx");
  dir.write("marble.tga", "x");
  dir.write("m.mtl", "newmtl m\nmap_Kd marble.cxc\nmap_Ns grain.cxs\n");
  auto obj = dir.write("s.obj", std::string("mtllib m.mtl\nusemtl m\n") + kTri + "f 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  ASSERT_EQ(m.materials.size(), 2u);
  EXPECT_EQ(m.materials[1].map_Kd->resolvedPath, (dir.path() / "marble.tga").string());
  EXPECT_TRUE(test::hasWarning(d, 2, "'marble.cxc' is a Wavefront texture file"))
      << test::allWarnings(d);
  EXPECT_TRUE(test::hasWarning(d, 3,
                               "texture 'grain.cxs' is a Wavefront texture file, which cannot be "
                               "read, and no image with the same base name was found: map ignored"))
      << test::allWarnings(d);
}

// A directory where a texture or a library should be: the warning says so, not "not found".
TEST(ModelLoader, ADirectoryOfTheAssetsNameIsSaidToBeOne) {
  testing::TempDir dir("asset-dir");
  std::filesystem::create_directories(dir.path() / "bump.png");
  std::filesystem::create_directories(dir.path() / "lib.mtl");
  dir.write("m.mtl", "newmtl m\nbump bump.png\n");
  auto obj = dir.write(
      "s.obj", std::string("mtllib lib.mtl\nmtllib m.mtl\nusemtl m\n") + kTri + "f 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  EXPECT_TRUE(hasWarning(d, 2, "texture 'bump.png' not found (")) << test::allWarnings(d);
  EXPECT_TRUE(hasWarning(d, 2, "bump.png is a directory, not a file): map ignored"))
      << test::allWarnings(d);
  EXPECT_TRUE(hasWarning(d, 1, "lib.mtl is a directory, not a file)")) << test::allWarnings(d);
}

}  // namespace
}  // namespace illum

namespace illum {
namespace {

// Just beyond the supported ±1e12: the message shows the digits that make it so (with six
// significant digits it read "at (1e+12, 0, 0) is out of range ... within ±1e12").
TEST(ModelLoader, OutOfRangeVertexShowsTheDigitsBeyondTheLimit) {
  testing::TempDir dir("far-vertex");
  auto obj = dir.write("s.obj", "v 0 0 0\nv 1.0000001e12 0 0\nv 0 1 0\nf 1 2 3\n");
  Diagnostics d;
  try {
    loadModel(obj, {}, d);
    FAIL() << "no LoadError";
  } catch (const LoadError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(":2: vertex 2 at (1.0000001e+12, 0, 0) is out of range"),
              std::string::npos)
        << message;
  }
}

// A number too large for a float (1e39) is a coordinate beyond the supported range, the same
// load error as 1e38; it was a "NaN/Inf coordinate" warning and the vertex became (0, 0, 0).
// "inf" and "nan" written as such stay the warning.
TEST(ModelLoader, CoordinatesBeyondFloatRangeAreOutOfRange) {
  testing::TempDir dir("float-overflow");
  for (const char* v : {"1e39 0 0", "0 -1e300 0"}) {
    auto obj = dir.write("s.obj", std::string("v 0 0 0\nv ") + v + "\nv 0 1 0\nf 1 2 3\n");
    Diagnostics d;
    try {
      loadModel(obj, {}, d);
      ADD_FAILURE() << v << ": no LoadError; " << test::allWarnings(d);
    } catch (const LoadError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(":2: vertex 2 at ("), std::string::npos) << message;
      EXPECT_NE(message.find("inf (beyond float's range)"), std::string::npos) << message;
      EXPECT_NE(message.find("is out of range"), std::string::npos) << message;
    }
  }
  auto obj = dir.write("s.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
  Diagnostics d;
  loadModel(obj, {}, d);
  EXPECT_TRUE(hasWarning(d, 2, "NaN/Inf coordinate: vertex replaced by (0,0,0)"))
      << test::allWarnings(d);
}

TEST(ModelLoader, HugeFileNamesAreCutInWarnings) {
  // A 100 KB name in mtllib, call and map_Kd gives warnings of a bounded size that still start
  // with the name (hostile-input hunt, m4); a path of ordinary length is quoted whole.
  testing::TempDir dir("long-names");
  const std::string huge(100000, 'n');
  const std::string ordinary = "textures/" + std::string(200, 'p') + ".png";
  dir.write("m.mtl",
            "newmtl a\nKd 1 1 1\nmap_Kd " + huge + ".png\nnewmtl b\nmap_Kd " + ordinary + "\n");
  Diagnostics d;
  loadModel(dir.write("l.obj", "mtllib m.mtl\nmtllib " + huge + ".mtl\ncall " + huge + ".obj\n" +
                                   kTri + "usemtl a\nf 1 2 3\nusemtl b\nf 1 2 3\n"),
            {}, d);
  int longOnes = 0;
  bool ordinaryWhole = false;
  for (const Diagnostic& w : d.all()) {
    EXPECT_LT(w.message.size(), 3000u) << w.message.substr(0, 200);
    if (w.message.find(std::string(1000, 'n')) != std::string::npos) ++longOnes;
    ordinaryWhole = ordinaryWhole || w.message.find(ordinary) != std::string::npos;
  }
  EXPECT_GE(longOnes, 3);  // mtllib, call and map_Kd each name the start of the file
  EXPECT_TRUE(ordinaryWhole);
}

TEST(ModelLoader, WideEncodingsOfCalledFilesAndLibrariesAreNamed) {
  // A UTF-16 library and a UTF-16 called OBJ are told apart from files that are not OBJ or
  // MTL at all, with the iconv call that converts them, at the statement that named them
  // (hostile-input hunt, m12).
  testing::TempDir dir("wide");
  auto utf16 = [](const std::string& text) {
    std::string out = "\xff\xfe";
    for (char c : text) out += c, out += '\0';
    return out;
  };
  dir.write("u16.mtl", utf16("newmtl a\nKd 1 0 0\n"));
  dir.write("u16.obj", utf16("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  Diagnostics d;
  const Model m = loadModel(dir.write("w.obj", std::string("mtllib u16.mtl\ncall u16.obj\n") +
                                                   kTri + "usemtl a\nf 1 2 3\n"),
                            {}, d);
  EXPECT_TRUE(hasWarning(d, 1, "is UTF-16 little-endian (with a byte-order mark) text; MTL files"));
  EXPECT_TRUE(hasWarning(d, 1, "iconv -f UTF-16LE -t UTF-8"));
  EXPECT_TRUE(hasWarning(d, 2, "is UTF-16 little-endian (with a byte-order mark) text; OBJ files"));
  EXPECT_EQ(m.mesh.triangleCount(), 1u);  // the called file's face is not read
}

}  // namespace
}  // namespace illum
