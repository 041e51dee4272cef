#include "scene/obj_parser.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "scene/model.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::countWarnings;
using test::hasWarning;

ObjData parse(std::string_view text, Diagnostics& d, int threads = 1) {
  return parseObjText(text, "t.obj", d, threads);
}

std::vector<int> cornerV(const ObjData& o, size_t face) {
  std::vector<int> r;
  const Face& f = o.faces[face];
  for (uint32_t k = 0; k < f.cornerCount; ++k) r.push_back(o.corners[f.firstCorner + k].v);
  return r;
}

TEST(ObjParser, VertexForms) {
  Diagnostics d;
  ObjData o = parse(
      "v 1 2 3\n"
      "v 1 2 3 0.5\n"
      "v 1 2 3 1 0 0\n"
      "v 1e2 -2.5E-1 +3\n"
      "v 1 2 3 0.1 0.2 0.3 9\n",
      d);
  ASSERT_EQ(o.positions.size(), 5u);
  EXPECT_EQ(o.positions[3], Vec3f(100.0f, -0.25f, 3.0f));
  EXPECT_EQ(o.weights[0], 1.0f);
  EXPECT_EQ(o.weights[1], 0.5f);
  ASSERT_EQ(o.vertexColors.size(), 5u);
  ASSERT_EQ(o.hasVertexColor.size(), 5u);
  EXPECT_EQ(o.hasVertexColor[0], 0);
  EXPECT_EQ(o.hasVertexColor[2], 1);
  EXPECT_EQ(o.vertexColors[2], Vec3f(1, 0, 0));
  EXPECT_EQ(o.vertexColors[0], Vec3f(1.0f));  // missing colour = white
  EXPECT_EQ(o.vertexColors[4], Vec3f(0.1f, 0.2f, 0.3f));
  EXPECT_TRUE(hasWarning(d, 5, "7 values"));
  // (Only some vertices have a colour: the others are white, and one warning says so.)
  EXPECT_TRUE(hasWarning(d, 0, "3 of 5 vertices have no colour")) << test::allWarnings(d);
  EXPECT_EQ(d.warningCount(), 2u);
}

// ZBrush's `#MRGB` blocks (obj-mtl-spec.md §4.7): 8 hex digits per vertex, MMRRGGBB, in vertex
// order, with or without blanks between entries, over several lines and chunks; the same
// colours as `v x y z r g b`. A bad entry warns at its column; extra entries are reported.
TEST(ObjParser, MrgbBlocksGiveTheVertexColours) {
  std::string withV, withMrgb, mrgb = "#MRGB ";
  for (int i = 0; i < 300; ++i) {
    const int r = (i * 37) % 256, g = (i * 91) % 256, b = (i * 13) % 256;
    withV += fmt::format("v {} 0 0 {} {} {}\n", i, r / 255.0, g / 255.0, b / 255.0);
    withMrgb += fmt::format("v {} 0 0\n", i);
    mrgb += fmt::format("ff{:02x}{:02x}{:02x}{}", r, g, b, i % 3 == 0 ? " " : "");
    if (i % 64 == 63) mrgb += "\n#MRGB ";
  }
  withMrgb += mrgb + "\nf 1 2 3\n";
  withV += "f 1 2 3\n";
  Diagnostics dv, dm;
  const ObjData v = parse(withV, dv);
  setObjChunkSizeForTesting(512);  // blocks and vertices in different chunks
  const ObjData m = parse(withMrgb, dm, 4);
  setObjChunkSizeForTesting(size_t(1) << 20);
  ASSERT_EQ(m.vertexColors.size(), 300u) << test::allWarnings(dm);
  EXPECT_EQ(dm.warningCount(), 0u) << test::allWarnings(dm);
  for (size_t i = 0; i < 300; ++i) {
    EXPECT_EQ(m.hasVertexColor[i], 1);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.vertexColors[i][c], v.vertexColors[i][c], 1e-6f) << i;
  }

  Diagnostics d;
  parse("v 0 0 0\nv 1 0 0\n#MRGB ff000000 ffzz00\n#MRGB ff0000ffff00ff00ffffffff\n", d);
  EXPECT_TRUE(hasWarning(d, 3, "'#MRGB' entry 'ffzz00' is not 8 hex digits"))
      << test::allWarnings(d);
  for (const auto& w : d.all())
    if (w.line == 3) EXPECT_EQ(w.column, 16);  // at ffzz00
  EXPECT_TRUE(hasWarning(d, 0, "4 '#MRGB' colours for 2 vertices: the last 2 are unused"))
      << test::allWarnings(d);
}

TEST(ObjParser, NoColorsMeansEmptyColorList) {
  Diagnostics d;
  ObjData o = parse("v 0 0 0\nv 1 0 0 2\n", d);
  EXPECT_TRUE(o.vertexColors.empty());
  EXPECT_EQ(o.weights[1], 2.0f);
}

TEST(ObjParser, NanAndBadNumbersKeepNumbering) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\n"
      "v nan 1 1\n"
      "v 1 1.#QNAN 1\n"
      "v 1 inf 1\n"
      "v 1 abc 1\n"
      "v 5 5 5\n"
      "f 1 2 6\n",
      d);
  ASSERT_EQ(o.positions.size(), 6u);
  for (int i = 1; i <= 4; ++i) EXPECT_EQ(o.positions[size_t(i)], Vec3f(0.0f)) << i;
  EXPECT_EQ(o.positions[5], Vec3f(5.0f));
  EXPECT_EQ(cornerV(o, 0), (std::vector<int>{0, 1, 5}));
  EXPECT_TRUE(hasWarning(d, 2, "NaN/Inf"));
  EXPECT_TRUE(hasWarning(d, 3, "bad number"));
  EXPECT_TRUE(hasWarning(d, 4, "NaN/Inf"));
  EXPECT_TRUE(hasWarning(d, 5, "bad number 'abc'"));
  // column of the bad token
  for (const auto& w : d.all())
    if (w.line == 2) {
      EXPECT_EQ(w.column, 3);
    }
}

// A bad colour or weight loses only that value: the position is sound and kept (it was
// replaced by (0,0,0) with a "NaN/Inf coordinate" warning), and the warning names the value.
TEST(ObjParser, BadColourOrWeightKeepsThePosition) {
  Diagnostics d;
  ObjData o = parse(
      "v 2 2 2 inf 0 0\n"
      "v 1 2 3 nan\n"
      "v 3 3 3 0.5 abc 0.5\n"
      "v 4 4 4 0.1 0.2 0.3\n",
      d);
  ASSERT_EQ(o.positions.size(), 4u);
  EXPECT_EQ(o.positions[0], Vec3f(2.0f));
  EXPECT_EQ(o.positions[1], Vec3f(1, 2, 3));
  EXPECT_EQ(o.positions[2], Vec3f(3.0f));
  EXPECT_EQ(o.weights[1], 1.0f);
  ASSERT_EQ(o.vertexColors.size(), 4u);
  EXPECT_EQ(o.hasVertexColor[0], 0);
  EXPECT_EQ(o.vertexColors[0], Vec3f(1.0f));
  EXPECT_EQ(o.vertexColors[2], Vec3f(1.0f));
  EXPECT_EQ(o.vertexColors[3], Vec3f(0.1f, 0.2f, 0.3f));
  EXPECT_TRUE(hasWarning(d, 1, "the vertex colour is not finite (NaN/Inf): white (1, 1, 1) used"))
      << test::allWarnings(d);
  EXPECT_TRUE(hasWarning(d, 2, "the weight w is not finite (NaN/Inf): 1 used"));
  EXPECT_TRUE(hasWarning(d, 3, "bad number 'abc' in the vertex colour: white (1, 1, 1) used"));
  EXPECT_EQ(countWarnings(d, 0, "coordinate"), 0);
  EXPECT_TRUE(hasWarning(d, 0, "3 of 4 vertices have no colour"));
  EXPECT_EQ(d.warningCount(), 4u);
  for (const auto& w : d.all())
    if (w.line == 1) EXPECT_EQ(w.column, 9);  // at 'inf'
}

TEST(ObjParser, TexcoordsNormalsParams) {
  Diagnostics d;
  ObjData o = parse("vt 0.25\nvt 0.25 0.75\nvt 0.25 0.75 0.5\nvn 0 0 5\nvp 0.5\nvp 1 2 3\n", d);
  ASSERT_EQ(o.texcoords.size(), 3u);
  EXPECT_EQ(o.texcoords[0], Vec3f(0.25f, 0, 0));
  EXPECT_EQ(o.texcoords[1], Vec3f(0.25f, 0.75f, 0));
  EXPECT_EQ(o.texcoords[2], Vec3f(0.25f, 0.75f, 0.5f));
  EXPECT_EQ(o.normals[0], Vec3f(0, 0, 5));           // kept as written
  EXPECT_EQ(o.paramVertices[0], Vec3f(0.5f, 0, 1));  // vp w defaults to 1
  EXPECT_EQ(o.paramVertices[1], Vec3f(1, 2, 3));
  EXPECT_TRUE(d.empty());
}

TEST(ObjParser, FaceCornerForms) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
      "vn 0 0 1\n"
      "f 1 2 3 4\n"
      "f 1/1 2/2 3/3 4/4\n"
      "f 1//1 2//1 3//1 4//1\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "fo 1 2 3\n",
      d);
  ASSERT_EQ(o.faces.size(), 5u);
  EXPECT_FALSE(o.faces[0].hasTexcoords);
  EXPECT_FALSE(o.faces[0].hasNormals);
  EXPECT_TRUE(o.faces[1].hasTexcoords);
  EXPECT_FALSE(o.faces[1].hasNormals);
  EXPECT_FALSE(o.faces[2].hasTexcoords);
  EXPECT_TRUE(o.faces[2].hasNormals);
  EXPECT_TRUE(o.faces[3].hasTexcoords && o.faces[3].hasNormals);
  const Corner& c = o.corners[o.faces[3].firstCorner + 2];
  EXPECT_EQ(c.v, 2);
  EXPECT_EQ(c.vt, 2);
  EXPECT_EQ(c.vn, 0);
  EXPECT_EQ(o.corners[o.faces[2].firstCorner].vt, -1);
  EXPECT_EQ(o.faces[4].cornerCount, 3u);
  EXPECT_EQ(o.faces[3].loc.line, 13u);
  EXPECT_TRUE(d.empty());
}

TEST(ObjParser, MixedCornerFormsWarnAndDropMissingComponents) {
  Diagnostics d;
  ObjData o = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2//1 3/1/1\n", d);
  ASSERT_EQ(o.faces.size(), 1u);
  EXPECT_FALSE(o.faces[0].hasTexcoords);
  EXPECT_TRUE(o.faces[0].hasNormals);
  for (uint32_t k = 0; k < 3; ++k) EXPECT_EQ(o.corners[k].vt, -1);
  EXPECT_TRUE(hasWarning(d, 6, "mixed corner forms"));
}

TEST(ObjParser, RelativeIndicesResolveAtTheirStatement) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
      "v 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\n"
      "vt 0 0\nvn 0 0 1\nf -1/-1/-1 -2/-1/-1 -3/-1/-1\n",
      d);
  ASSERT_EQ(o.faces.size(), 3u);
  EXPECT_EQ(cornerV(o, 0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(cornerV(o, 1), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(cornerV(o, 2), (std::vector<int>{5, 4, 3}));
  EXPECT_EQ(o.corners[o.faces[2].firstCorner].vt, 0);
  EXPECT_EQ(o.corners[o.faces[2].firstCorner].vn, 0);
  EXPECT_TRUE(d.empty());
}

// A relative vt or vn index reaching before the first entry costs the face only that attribute,
// as an absolute one out of range does, and the warning says so (not "element skipped").
TEST(ObjParser, RelativeAttributeIndexBeforeTheFirstKeepsTheFace) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/-3\n"  // 6: vn before the first
      "f 1/-2 2/1 3/1\n",       // 7: vt before the first
      d);
  ASSERT_EQ(o.faces.size(), 2u);
  EXPECT_FALSE(o.faces[0].hasNormals);
  EXPECT_TRUE(o.faces[0].hasTexcoords);
  EXPECT_FALSE(o.faces[1].hasTexcoords);
  EXPECT_EQ(countWarnings(d, 6,
                          "relative index -3 in 'f' reaches before the first vn; the face keeps "
                          "its positions without normals"),
            1)
      << test::allWarnings(d);
  EXPECT_EQ(countWarnings(d, 7,
                          "relative index -2 in 'f' reaches before the first vt; the face keeps "
                          "its positions without texture coordinates"),
            1)
      << test::allWarnings(d);
  EXPECT_EQ(countWarnings(d, 0, "skipped"), 0) << test::allWarnings(d);
}

// One sign only: "+-1" is a bad number as "-+1" is, never read as -1.
TEST(ObjParser, TwoSignsAreABadNumber) {
  for (const char* value : {"+-1", "-+1"}) {
    Diagnostics d;
    ObjData o = parse(std::string("v ") + value + " 2 3\n", d);
    ASSERT_EQ(o.positions.size(), 1u) << value;
    EXPECT_EQ(o.positions[0], Vec3f(0, 0, 0)) << value;
    EXPECT_TRUE(hasWarning(d, 1, std::string("bad number '") + value + "'"))
        << test::allWarnings(d);
  }
}

TEST(ObjParser, InvalidIndicesSkipTheElementWithLineAndColumn) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
      "f 0 1 2\n"        // 4: index 0
      "f 1 2 9\n"        // 5: beyond the count
      "f -4 -2 -1\n"     // 6: before the first vertex
      "f 1/5 2/5 3/5\n"  // 7: vt out of range
      "f 1 2\n"          // 8: too few corners
      "f 1 2 x\n"        // 9: malformed
      "f 1 2 3\n",       // 10: fine
      d);
  // A bad vt (or vn) drops only that attribute: the face on line 7 keeps its positions (the
  // partial-face rule of the first-contact issue).
  ASSERT_EQ(o.faces.size(), 2u);
  EXPECT_EQ(o.faces[0].loc.line, 7u);
  EXPECT_FALSE(o.faces[0].hasTexcoords);
  EXPECT_EQ(o.corners[o.faces[0].firstCorner].vt, -1);
  EXPECT_EQ(o.faces[1].loc.line, 10u);
  EXPECT_EQ(cornerV(o, 1), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(hasWarning(d, 7, "keeps its positions without texture coordinates"));
  EXPECT_TRUE(hasWarning(d, 4, "index 0"));
  EXPECT_TRUE(hasWarning(d, 5, "index 9"));
  EXPECT_TRUE(hasWarning(d, 6, "relative index -4"));
  EXPECT_TRUE(hasWarning(d, 7, "index 5"));
  EXPECT_TRUE(hasWarning(d, 8, "2 corners"));
  EXPECT_TRUE(hasWarning(d, 9, "malformed corner 'x'"));
  EXPECT_EQ(d.warningCount(), 6u);
  for (const auto& w : d.all()) {
    if (w.line == 5) {
      EXPECT_EQ(w.column, 7);
    }
    if (w.line == 6) {
      EXPECT_EQ(w.column, 3);
    }
    if (w.line == 7) {
      EXPECT_EQ(w.column, 5);
    }
    EXPECT_EQ(w.file, "t.obj");
  }
}

TEST(ObjParser, PointsAndLines) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
      "p 1 2 -1\n"
      "l 1 2 3\n"
      "l 1/1 2/2\n"
      "l 1\n"
      "p 0\n",
      d);
  ASSERT_EQ(o.points.size(), 1u);
  EXPECT_EQ(o.points[0].count, 3u);
  EXPECT_EQ(o.pointIndices, (std::vector<int32_t>{0, 1, 2}));
  ASSERT_EQ(o.lines.size(), 2u);
  EXPECT_EQ(o.lines[0].cornerCount, 3u);
  EXPECT_EQ(o.corners[o.lines[1].firstCorner + 1].vt, 1);
  EXPECT_TRUE(hasWarning(d, 9, "needs 2"));
  EXPECT_TRUE(hasWarning(d, 10, "index 0"));
}

// `g` lists the groups an element belongs to: the same names in another order are the same set
// (they made two sets and two object ids), in one chunk and across chunks.
TEST(ObjParser, GroupSetsDoNotDependOnTheNamesOrder) {
  for (size_t chunk : {size_t(1) << 20, size_t(24)}) {
    setObjChunkSizeForTesting(chunk);
    Diagnostics d;
    const ObjData o = parse(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\ng front cube\nf 1 2 3\ng cube front\nf 1 2 3\ng cube\nf 1 2 "
        "3\n",
        d, 2);
    setObjChunkSizeForTesting(size_t(1) << 20);
    ASSERT_EQ(o.faces.size(), 3u);
    EXPECT_EQ(o.faces[0].state.groupSet, o.faces[1].state.groupSet) << chunk;
    EXPECT_NE(o.faces[0].state.groupSet, o.faces[2].state.groupSet) << chunk;
    EXPECT_EQ(o.groupSets[size_t(o.faces[0].state.groupSet)],
              (std::vector<std::string>{"front", "cube"}));  // as first written
  }
}

TEST(ObjParser, GroupsObjectsSmoothingMaterials) {
  Diagnostics d;
  ObjData o = parse(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
      "f 1 2 3\n"
      "g front cube front\n"
      "s 1\n"
      "usemtl red\n"
      "o thing one\n"
      "f 1 2 3\n"
      "g\n"
      "s off\n"
      "usemtl (null)\n"
      "f 1 2 3\n"
      "g 选择\n"
      "s 4\n"
      "usemtl blue\n"
      "mg 2 0.5\n"
      "lod 3\n"
      "f 1 2 3\n"
      "s 0\n"
      "usemtl red\n"
      "g cube front\n"
      "f 1 2 3\n",
      d);
  ASSERT_EQ(o.faces.size(), 5u);
  EXPECT_EQ(o.groupSets[0], (std::vector<std::string>{"default"}));
  const ElementState& s0 = o.faces[0].state;
  EXPECT_EQ(s0.material, -1);
  EXPECT_EQ(s0.groupSet, 0);
  EXPECT_EQ(s0.smoothingGroup, 0);
  EXPECT_EQ(s0.object, -1);
  const ElementState& s1 = o.faces[1].state;
  EXPECT_EQ(o.groupSets[size_t(s1.groupSet)], (std::vector<std::string>{"front", "cube"}));
  EXPECT_EQ(s1.smoothingGroup, 1);
  EXPECT_EQ(o.materialNames[size_t(s1.material)], "red");
  EXPECT_EQ(o.objectNames[size_t(s1.object)], "thing one");
  EXPECT_EQ(o.faces[2].state.groupSet, 0);
  EXPECT_EQ(o.faces[2].state.smoothingGroup, 0);
  EXPECT_EQ(o.faces[2].state.material, -1);
  const ElementState& s3 = o.faces[3].state;
  EXPECT_EQ(o.groupSets[size_t(s3.groupSet)], (std::vector<std::string>{"选择"}));
  EXPECT_EQ(s3.smoothingGroup, 4);
  EXPECT_EQ(s3.mergingGroup, 2);
  EXPECT_EQ(s3.lod, 3);
  EXPECT_EQ(o.materialNames, (std::vector<std::string>{"red", "blue"}));
  ASSERT_EQ(o.materialNameLocs.size(), 2u);
  EXPECT_EQ(o.materialNameLocs[0].line, 7u);
  EXPECT_EQ(o.faces[4].state.material, s1.material);
  EXPECT_EQ(o.faces[4].state.smoothingGroup, 0);
  // "cube front" is the set "front cube" is (§1.9: the groups an element belongs to)
  EXPECT_EQ(o.groupSets.size(), 3u);
  EXPECT_EQ(o.faces[4].state.groupSet, s1.groupSet);
  EXPECT_TRUE(d.empty()) << d.all().front().message;
}

TEST(ObjParser, MtllibForms) {
  Diagnostics d;
  ObjData o = parse(
      "mtllib a.mtl b.mtl\n"
      "mtllib my lib.mtl\n"
      "mtllib my\\ lib.mtl \"other lib.mtl\" c\\d.mtl\n",
      d);
  const auto& l = o.materialLibraries;
  ASSERT_EQ(l.size(), 7u);
  EXPECT_EQ(l[0].name, "a.mtl");
  EXPECT_EQ(l[1].name, "b.mtl");
  EXPECT_EQ(l[0].statement, 0u);
  EXPECT_EQ(l[1].statement, 0u);
  EXPECT_EQ(l[2].name, "my");
  EXPECT_EQ(l[3].name, "lib.mtl");
  EXPECT_EQ(l[2].wholeRemainder, "my lib.mtl");
  EXPECT_EQ(l[2].statement, 1u);
  EXPECT_EQ(l[4].name, "my lib.mtl");
  EXPECT_EQ(l[5].name, "other lib.mtl");
  EXPECT_EQ(l[6].name, "c/d.mtl");
  EXPECT_EQ(l[6].loc.line, 3u);
  // The statement's remainder is kept with its first name only: a copy with every name made
  // one line of n names take n times its length (200,000 names took all the memory there was).
  EXPECT_EQ(l[0].wholeRemainder, "a.mtl b.mtl");
  EXPECT_EQ(l[1].wholeRemainder, "");
  EXPECT_EQ(l[3].wholeRemainder, "");
  EXPECT_EQ(l[4].wholeRemainder, "my\\ lib.mtl \"other lib.mtl\" c\\d.mtl");
  EXPECT_EQ(l[5].wholeRemainder, "");
}

// A `g` line's repeated names count once, in first-use order, on the short path (up to eight
// names compared directly) and on the long one (a set).
TEST(ObjParser, GroupNamesCountOnceHoweverMany) {
  Diagnostics d;
  std::string many = "g";
  std::vector<std::string> expected;
  for (int i = 0; i < 40; ++i) {
    many += " n" + std::to_string(i % 13);
    if (i < 13) expected.push_back("n" + std::to_string(i));
  }
  ObjData o = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\ng b a b a\nf 1 2 3\n" + many + "\nf 1 2 3\n", d);
  ASSERT_EQ(o.faces.size(), 2u);
  EXPECT_EQ(o.groupSets[size_t(o.faces[0].state.groupSet)], (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(o.groupSets[size_t(o.faces[1].state.groupSet)], expected);
}

TEST(ObjParser, RawAndUnsupportedStatements) {
  Diagnostics d;
  ObjData o = parse(
      "cstype bspline\n"
      "deg 3\n"
      "bevel on\n"
      "call part.obj 3\n"
      "csh touch /tmp/should-not-exist\n"
      "frobnicate 1 2\n"
      "frobnicate 3\n"
      "shadow_obj proxy.obj\n"
      "bzp 1 2 3\n",
      d);
  ASSERT_EQ(o.unrenderedStatements.size(), 7u);
  EXPECT_EQ(o.unrenderedStatements[0].keyword, "cstype");
  EXPECT_EQ(o.unrenderedStatements[0].args, (std::vector<std::string>{"bspline"}));
  EXPECT_EQ(o.unrenderedStatements[3].keyword, "call");
  EXPECT_EQ(o.unrenderedStatements[3].loc.line, 4u);
  EXPECT_EQ(o.unrenderedStatements[4].keyword, "csh");
  EXPECT_TRUE(hasWarning(d, 4, "'part.obj' not found"));  // call is executed now (§1.3)
  EXPECT_TRUE(hasWarning(d, 5, "never executed"));
  EXPECT_TRUE(hasWarning(d, 6, "unknown statement 'frobnicate'"));
  EXPECT_TRUE(hasWarning(d, 7, "unknown statement 'frobnicate'"));
  int sameCategory = 0;
  for (const auto& w : d.all()) sameCategory += w.category == "obj-unknown:frobnicate";
  EXPECT_EQ(sameCategory, 2);
  EXPECT_FALSE(std::filesystem::exists("/tmp/should-not-exist"));
}

TEST(ObjParser, LexicalVariantsEqualTheCleanFile) {
  const std::string clean =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\n"
      "g a b\nusemtl tex#1\n"
      "f 1/1 2/1 3/1 4/1\n"
      "bmat u 1 2 3 4 5 6\n";
  const std::string messy =
      "\xEF\xBB\xBF# header comment\r\n"
      "v\t0 0 0\r\n"
      "  v 1 0 0   # trailing comment\r\n"
      "v 1 \\\r\n"
      "  1 0\r\n"
      "v 0 1 0\r\n"
      "vt 0 0\r\n"
      "\r\n"
      "g a \\ b\r\n"
      "usemtl tex#1\r\n"
      "f 1/1 2/1 \\\r\n"
      "3/1 \\\r\n"
      "\t4/1\r\n"
      "bmat u 1 2 3 \\\n"
      "4 5 6   \n";
  Diagnostics d1, d2;
  ObjData a = parseObjText(clean, "t.obj", d1, 1);
  ObjData b = parseObjText(messy, "t.obj", d2, 1);
  // bmat is kept for the free-form reader (scene/freeform_surfaces.h), which warns only where
  // an element cannot use it: the parse itself has nothing to say about either file.
  EXPECT_EQ(d1.warningCount(), 0u);
  EXPECT_EQ(d2.warningCount(), 0u);
  EXPECT_EQ(a.positions, b.positions);
  ASSERT_EQ(b.faces.size(), 1u);
  EXPECT_EQ(cornerV(a, 0), cornerV(b, 0));
  EXPECT_TRUE(b.faces[0].hasTexcoords);
  EXPECT_EQ(b.materialNames, (std::vector<std::string>{"tex#1"}));
  EXPECT_EQ(b.groupSets, a.groupSets);
  ASSERT_EQ(b.unrenderedStatements.size(), 1u);
  EXPECT_EQ(b.unrenderedStatements[0].args, a.unrenderedStatements[0].args);
  EXPECT_EQ(b.faces[0].loc.line, 11u);  // physical line where the statement starts
  EXPECT_EQ(b.unrenderedStatements[0].loc.line, 14u);
}

TEST(ObjParser, UnterminatedContinuationAtEndOfFile) {
  Diagnostics d;
  ObjData o = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 \\\n", d);
  EXPECT_EQ(o.faces.size(), 1u);
  EXPECT_TRUE(hasWarning(d, 4, "continuation"));
  Diagnostics d2;
  parse("v 0 0 0 \\", d2);
  EXPECT_TRUE(hasWarning(d2, 1, "continuation"));
}

// §1.1 continues comments too: the statement a comment ending in '\' swallows is lost, and
// the line that held it is warned (hostile-input hunt, m7), for any chunking; a continuation
// into a blank line loses nothing and says nothing.
TEST(ObjParser, ACommentEndingInABackslashSaysWhichLineItSwallows) {
  std::string text = "v 0 0 0\nv 1 0 0\n# C:\\models\\ \n  v 0 1 0\nv 0 1 0\n";
  for (int i = 0; i < 60; ++i) text += "f 1 2 3\n# a folder\\\n\n";
  Diagnostics d;
  ObjData o = parse(text, d);
  EXPECT_EQ(o.positions.size(), 3u);
  EXPECT_EQ(o.faces.size(), 60u);
  EXPECT_TRUE(hasWarning(d, 4, "continues the comment before it"));
  EXPECT_EQ(d.warningCount(), 1u) << test::allWarnings(d);
  setObjChunkSizeForTesting(64);
  Diagnostics many;
  parseObjText(text, "t.obj", many, 4);
  setObjChunkSizeForTesting(size_t(1) << 20);
  EXPECT_EQ(many.warningCount(), 1u) << test::allWarnings(many);
  EXPECT_TRUE(hasWarning(many, 4, "continues the comment before it"));
}

TEST(ObjParser, VeryLongLine) {
  std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int i = 0; i < 200000; ++i) text += i % 2 ? " 1" : " 2";
  text += " 3\n";
  Diagnostics d;
  ObjData o = parse(text, d);
  ASSERT_EQ(o.faces.size(), 1u);
  EXPECT_EQ(o.faces[0].cornerCount, 200001u);
}

TEST(ObjParser, FileReadAndMissingFile) {
  testing::TempDir dir("objfile");
  auto p = dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  Diagnostics d;
  ObjData o = parseObjFile(p, d, 1);
  EXPECT_EQ(o.faces.size(), 1u);
  EXPECT_EQ(o.files[0], p.string());
  EXPECT_THROW(parseObjFile(dir.path() / "missing.obj", d, 1), LoadError);
  auto empty = dir.write("empty.obj", "");
  EXPECT_TRUE(parseObjFile(empty, d, 1).positions.empty());
}

// Deterministic generated file with negative indices and state changes everywhere.
std::string generatedObj(int blocks) {
  std::mt19937 rng(7);
  std::ostringstream s;
  s << "mtllib lib.mtl\n";
  for (int b = 0; b < blocks; ++b) {
    for (int k = 0; k < 4; ++k)
      s << "v " << (rng() % 1000) * 0.01 << ' ' << (rng() % 1000) * 0.01 << ' ' << b << '\n';
    s << "vt 0." << (rng() % 100) << " 0.5\nvn 0 0 1\n";
    if (b % 3 == 0) s << "usemtl m" << (rng() % 7) << '\n';
    if (b % 5 == 0) s << "s " << (rng() % 3) << '\n';
    if (b % 7 == 0) s << "g g" << (rng() % 4) << " shared\n";
    if (b % 11 == 0) s << "o obj" << (rng() % 5) << '\n';
    if (b % 13 == 0) s << "f 1 2 0\n";          // invalid
    if (b % 17 == 0) s << "f -999999 -1 -2\n";  // too negative
    if (b % 19 == 0) s << "curv 0 1 \\\n  -1 -2\n";
    s << "f -4/-1/-1 -3/-1/-1 -2/-1/-1 -1/-1/-1\n";
    s << "f " << (rng() % (4 * b + 4)) + 1 << ' ' << 4 * b + 1 << ' ' << 4 * b + 2 << '\n';
    if (b % 23 == 0) s << "l -1 -2 -3\np -1 1\n";
    if (b % 29 == 0) s << "v 1 2 3 0.5 0.5 0.5\n";
  }
  return s.str();
}

void expectSame(const ObjData& a, const ObjData& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.vertexColors, b.vertexColors);
  EXPECT_EQ(a.hasVertexColor, b.hasVertexColor);
  EXPECT_EQ(a.texcoords, b.texcoords);
  EXPECT_EQ(a.normals, b.normals);
  ASSERT_EQ(a.corners.size(), b.corners.size());
  for (size_t i = 0; i < a.corners.size(); ++i) {
    ASSERT_EQ(a.corners[i].v, b.corners[i].v) << i;
    ASSERT_EQ(a.corners[i].vt, b.corners[i].vt) << i;
    ASSERT_EQ(a.corners[i].vn, b.corners[i].vn) << i;
  }
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (size_t i = 0; i < a.faces.size(); ++i) {
    const Face &x = a.faces[i], &y = b.faces[i];
    ASSERT_EQ(x.firstCorner, y.firstCorner);
    ASSERT_EQ(x.cornerCount, y.cornerCount);
    ASSERT_EQ(x.loc.line, y.loc.line);
    ASSERT_EQ(x.state.material, y.state.material) << i;
    ASSERT_EQ(x.state.smoothingGroup, y.state.smoothingGroup) << i;
    ASSERT_EQ(x.state.groupSet, y.state.groupSet) << i;
    ASSERT_EQ(x.state.object, y.state.object) << i;
  }
  ASSERT_EQ(a.lines.size(), b.lines.size());
  for (size_t i = 0; i < a.lines.size(); ++i)
    EXPECT_EQ(a.lines[i].firstCorner, b.lines[i].firstCorner);
  EXPECT_EQ(a.pointIndices, b.pointIndices);
  EXPECT_EQ(a.materialNames, b.materialNames);
  EXPECT_EQ(a.groupSets, b.groupSets);
  EXPECT_EQ(a.objectNames, b.objectNames);
  ASSERT_EQ(a.unrenderedStatements.size(), b.unrenderedStatements.size());
  for (size_t i = 0; i < a.unrenderedStatements.size(); ++i) {
    EXPECT_EQ(a.unrenderedStatements[i].loc.line, b.unrenderedStatements[i].loc.line);
    EXPECT_EQ(a.unrenderedStatements[i].args, b.unrenderedStatements[i].args);
  }
}

TEST(ObjParser, ResultIndependentOfThreadCount) {
  std::string text = generatedObj(3000);
  setObjChunkSizeForTesting(2048);  // many chunks, every one with state changes
  Diagnostics d1, d4, d3;
  ObjData one = parseObjText(text, "g.obj", d1, 1);
  ObjData four = parseObjText(text, "g.obj", d4, 4);
  ObjData three = parseObjText(text, "g.obj", d3, 3);
  setObjChunkSizeForTesting(size_t(1) << 20);
  EXPECT_GT(one.faces.size(), 5000u);
  expectSame(one, four);
  expectSame(one, three);
  auto w1 = d1.all(), w4 = d4.all();
  ASSERT_EQ(w1.size(), w4.size());
  ASSERT_GT(w1.size(), 100u);
  for (size_t i = 0; i < w1.size(); ++i) {
    EXPECT_EQ(w1[i].line, w4[i].line) << i;
    EXPECT_EQ(w1[i].column, w4[i].column) << i;
    EXPECT_EQ(w1[i].message, w4[i].message) << i;
  }
}

}  // namespace
}  // namespace illum
