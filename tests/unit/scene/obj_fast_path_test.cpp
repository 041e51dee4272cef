// The OBJ reader's plain-line fast paths must read exactly what the general token path reads.
// A leading blank keeps a statement off the fast path, so each line is parsed both ways.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <sstream>

#include "scene/obj_parser.h"
#include "scene/text_lexer.h"
#include "scene_test_util.h"

namespace illum {
namespace {

ObjData parse(const std::string& text, Diagnostics& d, int threads = 1) {
  return parseObjText(text, "t.obj", d, threads);
}

// Same text with every line indented: only the general path applies.
std::string indented(const std::string& text) {
  std::string r = " ";
  for (char c : text) {
    r += c;
    if (c == '\n') r += ' ';
  }
  return r;
}

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

TEST(ObjFastPath, NumbersMatchTheTokenPath) {
  std::mt19937 rng(3);
  std::ostringstream s;
  // halfway cases (exact float midpoints), signs, zeros, long and short forms, exponents
  s << "v 8388608.5 8388609.5 4194304.25\nv -0 -0.0 0.0000001\nv 1. .5 1e3\n"
    << "v 123456789012 0.000000000001 16777217\nv 9999999.9999999 -7.5e-3 3.4028235e38\n";
  for (int i = 0; i < 20000; ++i) {
    s << 'v';
    for (int k = 0; k < 3; ++k) {
      s << ' ' << (rng() & 1 ? "-" : "") << rng() % 10000000;
      if (int frac = int(rng() % 9)) {
        s << '.';
        for (int j = 0; j < frac; ++j) s << char('0' + rng() % 10);
      }
    }
    s << '\n';
  }
  s << "vt 0.25 0.5\nvt 0.125\nvn 0 0.707107 -0.707107\nvp 0.5 0.25\n";
  Diagnostics d1, d2;
  ObjData fast = parse(s.str(), d1), slow = parse(indented(s.str()), d2);
  EXPECT_TRUE(d1.empty());
  EXPECT_TRUE(d2.empty());
  EXPECT_TRUE(sameBits(fast.positions, slow.positions));
  EXPECT_TRUE(sameBits(fast.texcoords, slow.texcoords));
  EXPECT_TRUE(sameBits(fast.normals, slow.normals));
  EXPECT_TRUE(sameBits(fast.paramVertices, slow.paramVertices));
  EXPECT_EQ(fast.positions.size(), 20005u);
}

TEST(ObjFastPath, FacesMatchTheTokenPath) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
      "f 1 2 3\nf 1/1 2/2 3/1\nf 1//1 2//1 3//1 4//1\nf 1/1/1 2/2/1 3/1/1\n"
      "f 01 002 0003\nf 1 2 3 \r\nf\t1\t2\t3\n"
      "f 1/1 2 3\n"         // mixed forms: warning, texcoords dropped
      "f 1 2\n"             // too few corners
      "f 0 1 2\n"           // zero index
      "f 1 2 9\n"           // out of range
      "f 1 2 1234567890\n"  // 10 digits
      "f 1 2 3 # comment\nf 1 2 3#x\nf -1 -2 -3\nf 1 2 3/\n";
  Diagnostics d1, d2;
  ObjData fast = parse(text, d1), slow = parse(indented(text), d2);
  ASSERT_EQ(fast.faces.size(), slow.faces.size());
  for (size_t i = 0; i < fast.faces.size(); ++i) {
    EXPECT_EQ(fast.faces[i].firstCorner, slow.faces[i].firstCorner);
    EXPECT_EQ(fast.faces[i].cornerCount, slow.faces[i].cornerCount);
    EXPECT_EQ(fast.faces[i].hasTexcoords, slow.faces[i].hasTexcoords);
    EXPECT_EQ(fast.faces[i].hasNormals, slow.faces[i].hasNormals);
    EXPECT_EQ(fast.faces[i].loc.line, slow.faces[i].loc.line);
  }
  ASSERT_EQ(fast.corners.size(), slow.corners.size());
  for (size_t i = 0; i < fast.corners.size(); ++i) {
    EXPECT_EQ(fast.corners[i].v, slow.corners[i].v);
    EXPECT_EQ(fast.corners[i].vt, slow.corners[i].vt);
    EXPECT_EQ(fast.corners[i].vn, slow.corners[i].vn);
  }
  auto w1 = d1.all(), w2 = d2.all();
  ASSERT_EQ(w1.size(), w2.size());
  EXPECT_GE(w1.size(), 6u);
  for (size_t i = 0; i < w1.size(); ++i) {
    EXPECT_EQ(w1[i].line, w2[i].line);
    EXPECT_EQ(w1[i].column + 1, w2[i].column) << i;  // every line was indented by one
    EXPECT_EQ(w1[i].message, w2[i].message);
  }
}

// A '/' with no index after it (`3/`) is a malformed corner wherever the statement ends: LF,
// CRLF (§6.1 item 12: the same as LF), a trailing comment or the end of the text; never a
// corner `3` accepted silently, nor a "mixed forms" face.
TEST(ObjFastPath, SlashWithoutIndexIsMalformedAtAnyStatementEnd) {
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\n";
  for (const char* face : {"f 1 2 3/", "f 1/1 2/1 3/"}) {
    for (const char* end : {"\n", "\r\n", " # c\n", ""}) {
      for (bool indent : {false, true}) {
        std::string text = vertices + face + end;
        if (indent) text = indented(text);
        Diagnostics d;
        ObjData o = parse(text, d);
        const std::string where = std::string(face) + " ending " + excerpt(end);
        EXPECT_EQ(o.faces.size(), 0u) << where;
        EXPECT_EQ(test::countWarnings(d, 5, "malformed corner '3/' in 'f'; element skipped"), 1)
            << where << "\n"
            << test::allWarnings(d);
        EXPECT_EQ(d.warningCount(), 1u) << where << "\n" << test::allWarnings(d);
      }
    }
  }
}

TEST(ObjFastPath, ShortDecimalIsExactlyRounded) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200000; ++i) {
    std::string t = std::to_string(rng() % 10000000) + "." + std::to_string(rng() % 10000000);
    if (rng() & 1) t = "-" + t;
    std::string buf = t + "                        ";
    float fast = 0, ref = 0;
    bool halfway = false;
    const char* end = lex::shortDecimal(buf.data(), buf.data() + buf.size(), fast, halfway);
    ASSERT_TRUE(lex::parseFloat(t, ref));
    if (!end || halfway) continue;
    ASSERT_EQ(end, buf.data() + t.size()) << t;
    ASSERT_EQ(std::memcmp(&fast, &ref, sizeof fast), 0) << t;
  }
}

// Chunks where only a later one has vertex colours, where the first drops elements, and with
// state set in the first chunk only: the same result for any chunking.
TEST(ObjFastPath, MergeEdgeCasesIndependentOfChunking) {
  std::ostringstream s;
  s << "usemtl a\ns 2\no thing\ng left right\n";
  for (int i = 0; i < 400; ++i) s << "v " << i << " 0.5 -" << i << ".25\n";
  s << "f 1 2 999999\np 1 -1\nl 1 2 3\nf 1 2 0\n";
  for (int i = 1; i + 2 <= 400; ++i) s << "f " << i << ' ' << i + 1 << ' ' << i + 2 << '\n';
  for (int i = 0; i < 400; ++i) s << "v 1 2 3 0.1 0.2 0.3\nf -1 -2 -3\n";
  for (int i = 0; i < 400; ++i) s << "vt 0.5 0.5\nf 1/1 2/1 3/1\n";
  const std::string text = s.str();
  Diagnostics d1, d3;
  ObjData one = parse(text, d1, 1);
  setObjChunkSizeForTesting(512);
  ObjData many = parse(text, d3, 3);
  setObjChunkSizeForTesting(size_t(1) << 20);
  EXPECT_TRUE(sameBits(one.positions, many.positions));
  EXPECT_TRUE(sameBits(one.vertexColors, many.vertexColors));
  EXPECT_EQ(one.hasVertexColor, many.hasVertexColor);
  EXPECT_EQ(one.pointIndices, many.pointIndices);
  ASSERT_EQ(one.faces.size(), many.faces.size());
  for (size_t i = 0; i < one.faces.size(); ++i) {
    EXPECT_EQ(one.faces[i].firstCorner, many.faces[i].firstCorner);
    EXPECT_EQ(one.faces[i].loc.line, many.faces[i].loc.line);
    EXPECT_EQ(one.faces[i].state.material, many.faces[i].state.material);
    EXPECT_EQ(one.faces[i].state.groupSet, many.faces[i].state.groupSet);
    EXPECT_EQ(one.faces[i].state.object, many.faces[i].state.object);
    EXPECT_EQ(one.faces[i].state.smoothingGroup, many.faces[i].state.smoothingGroup);
  }
  ASSERT_EQ(one.corners.size(), many.corners.size());
  for (size_t i = 0; i < one.corners.size(); ++i) EXPECT_EQ(one.corners[i].v, many.corners[i].v);
  EXPECT_EQ(d1.all().size(), d3.all().size());
  EXPECT_EQ(one.vertexColors.size(), one.positions.size());
}

}  // namespace
}  // namespace illum
