// OBJ `call` (obj-mtl-spec.md §1.3, §5 item 19): textual inclusion with `$n` substitution,
// numbering continuing into and out of the called file, diagnostics naming the called file.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scene/obj_parser.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::countWarnings;
using test::hasWarning;
using testing::TempDir;

// Warnings whose file ends with `file` (0 = any line) and whose message contains `text`.
int warningsIn(const Diagnostics& d, std::string_view file, int line, std::string_view text) {
  int n = 0;
  for (const auto& w : d.all())
    if (w.file.ends_with(file) && (line == 0 || w.line == line) &&
        w.message.find(text) != std::string::npos)
      ++n;
  return n;
}

std::vector<int> cornerV(const ObjData& o, size_t face) {
  std::vector<int> r;
  const Face& f = o.faces[face];
  for (uint32_t k = 0; k < f.cornerCount; ++k) r.push_back(o.corners[f.firstCorner + k].v);
  return r;
}

size_t fileIndex(const ObjData& o, std::string_view name) {
  for (size_t i = 0; i < o.files.size(); ++i)
    if (o.files[i].ends_with(name)) return i;
  return size_t(-1);
}

TEST(ObjCall, SubstitutionNumberingAndLocations) {
  TempDir dir("call-basic");
  dir.write("part.obj",
            "# part\n"
            "s $1\n"
            "g part$1\n"
            "f -3 -2 -1\n"  // line 4: the caller's vertices, by relative index
            "v 0 0 1\n"
            "v 1 0 1\n"
            "v 1 1 1\n"
            "usemtl inner\n");
  auto top = dir.write("top.obj",
                       "v 0 0 0\n"
                       "v 1 0 0\n"
                       "v 1 1 0\n"
                       "usemtl outer\n"
                       "call part.obj 3\n"
                       "f 4 5 6\n"  // line 6: vertices defined inside the call
                       "f -3 -2 -1\n"
                       "g after\n"
                       "f 1 2 3\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(d.warningCount(), 0u);
  ASSERT_EQ(o.files.size(), 2u);
  EXPECT_EQ(o.files[0], top.string());
  EXPECT_TRUE(o.files[1].ends_with("part.obj"));
  ASSERT_EQ(o.positions.size(), 6u);
  EXPECT_EQ(o.positions[3], Vec3f(0, 0, 1));
  ASSERT_EQ(o.faces.size(), 4u);

  EXPECT_EQ(cornerV(o, 0), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(o.faces[0].loc.file, 1u);
  EXPECT_EQ(o.faces[0].loc.line, 4u);
  EXPECT_EQ(o.faces[0].state.smoothingGroup, 3);  // `s $1`
  EXPECT_EQ(o.groupSets[size_t(o.faces[0].state.groupSet)], (std::vector<std::string>{"part3"}));
  EXPECT_EQ(o.materialNames[size_t(o.faces[0].state.material)], "outer");  // state carries in

  EXPECT_EQ(cornerV(o, 1), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(cornerV(o, 2), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(o.faces[1].loc.file, 0u);
  EXPECT_EQ(o.faces[1].loc.line, 6u);
  EXPECT_EQ(o.faces[1].state.smoothingGroup, 3);  // ... and out
  EXPECT_EQ(o.materialNames[size_t(o.faces[1].state.material)], "inner");
  EXPECT_EQ(o.groupSets[size_t(o.faces[3].state.groupSet)], (std::vector<std::string>{"after"}));
  EXPECT_EQ(o.faces[3].loc.line, 9u);

  // The call is kept as a record at its own place; the material's first use is in part.obj.
  ASSERT_EQ(o.unrenderedStatements.size(), 1u);
  EXPECT_EQ(o.unrenderedStatements[0].keyword, "call");
  EXPECT_EQ(o.unrenderedStatements[0].args, (std::vector<std::string>{"part.obj", "3"}));
  EXPECT_EQ(o.unrenderedStatements[0].loc.file, 0u);
  EXPECT_EQ(o.unrenderedStatements[0].loc.line, 5u);
  ASSERT_EQ(o.materialNameLocs.size(), 2u);
  EXPECT_EQ(o.materialNameLocs[1].file, 1u);
  EXPECT_EQ(o.materialNameLocs[1].line, 8u);
}

// Columns in a called file are those of the file as written, not of its text after `$n`
// substitution (`v $1 zz 0` with $1 = 0.123456789 warned at column 15).
TEST(ObjCall, ColumnsAreThoseOfTheFileAsWritten) {
  TempDir dir("call-columns");
  dir.write("sub.obj",
            "v 0 0 0\n"
            "v $1 zz 0\n"   // line 2: 'zz' at column 6
            "v 1 $2 0\n"    // line 3: the bad argument: at its `$2`, column 5
            "v $1 $1 yy\n"  // line 4: after two arguments, 'yy' at column 9
            "v 1 1 qq\n");  // line 5: no substitution, column 7
  auto top = dir.write("top.obj", "call sub.obj 0.123456789 abc\n");
  Diagnostics d;
  parseObjFile(top, d, 1);
  auto columnAt = [&](int line) {
    for (const auto& w : d.all())
      if (w.file.ends_with("sub.obj") && w.line == line) return w.column;
    return -1;
  };
  EXPECT_EQ(columnAt(2), 6) << test::allWarnings(d);
  EXPECT_EQ(columnAt(3), 5);
  EXPECT_EQ(columnAt(4), 9);
  EXPECT_EQ(columnAt(5), 7);
}

TEST(ObjCall, DiagnosticsNameTheCalledFile) {
  TempDir dir("call-diag");
  dir.write("sub/part.obj",
            "v 0 0 0\n"
            "v 1 0 0\n"
            "v 1 1 0\n"
            "v 1 bad 0\n"  // line 4, column 5
            "f 1 2 9\n"    // line 5: out of range (only 4 vertices in all)
            "l $2 $3\n");  // $2/$3 missing: one warning for the call
  auto top = dir.write("top.obj",
                       "# caller\n"
                       "call \"sub\\part.obj\" 1\n"
                       "frobnicate\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(warningsIn(d, "part.obj", 4, "bad number"), 1);
  for (const auto& w : d.all()) {
    if (w.message.find("bad number") != std::string::npos) {
      EXPECT_EQ(w.column, 5);
    }
  }
  EXPECT_EQ(warningsIn(d, "part.obj", 5, "out of range"), 1);
  EXPECT_EQ(warningsIn(d, "part.obj", 6, "has no argument"), 1);
  EXPECT_EQ(warningsIn(d, "top.obj", 3, "unknown statement"), 1);
  EXPECT_EQ(o.faces.size(), 0u);
  // `l $2 $3` became `l` (no vertices)
  EXPECT_EQ(warningsIn(d, "part.obj", 6, "line with 0 vertex"), 1);
  EXPECT_EQ(fileIndex(o, "part.obj"), 1u);
}

// An argument no `$n` of the called file asks for is warned at the call, at that argument.
TEST(ObjCall, UnusedArgumentsAreWarnedAtTheCall) {
  TempDir dir("call-unused");
  dir.write("part.obj", "v $1 0 0\nv 1 $3 0\nv 1 1 0\nf 1 2 3\n");
  auto top = dir.write("top.obj",
                       "call part.obj 0 x 0 y z\n"
                       "call part.obj 0 7 0\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(o.faces.size(), 2u);
  ASSERT_EQ(warningsIn(d, "top.obj", 0, "not used"), 2) << test::allWarnings(d);
  for (const auto& w : d.all()) {
    if (w.message.find("not used") == std::string::npos) continue;
    EXPECT_EQ(w.column, 17) << w.message;  // the first unused argument: 'x', then '7'
    EXPECT_NE(w.message.find(w.line == 1 ? "3 of its 5 argument(s) not used: the file has no "
                                           "$2, $4, $5"
                                         : "1 of its 3 argument(s) not used: the file has no $2;"),
              std::string::npos)
        << w.message;
  }
  // Once the file asks for $2 as well, the same call says nothing of its arguments.
  Diagnostics before;
  dir.write("all.obj", "call part.obj 0 1 0\n");
  parseObjFile(dir.path() / "all.obj", before, 1);
  EXPECT_EQ(warningsIn(before, "all.obj", 0, "not used"), 1);
  dir.write("part.obj", "v $1 0 0\nv 1 $3 0\nv $2 1 0\nf 1 2 3\n");
  Diagnostics none;
  parseObjFile(dir.path() / "all.obj", none, 1);
  EXPECT_TRUE(none.empty()) << test::allWarnings(none);
}

// A `$` followed by more digits than any argument count is one token naming no argument: it is
// replaced whole and quoted whole (it was cut after nine digits, the rest left in the text).
TEST(ObjCall, AnAbsurdArgumentNumberIsOneToken) {
  TempDir dir("call-dollar");
  dir.write("part.obj", "v 1 2 3$99999999999999999999\nv $1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto top = dir.write("top.obj", "call part.obj 5\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  ASSERT_EQ(o.positions.size(), 3u) << test::allWarnings(d);
  EXPECT_EQ(o.positions[0], Vec3f(1, 2, 3));
  EXPECT_EQ(o.positions[1].x, 5.0f);
  EXPECT_EQ(warningsIn(d, "part.obj", 1, "'$99999999999999999999' has no argument"), 1)
      << test::allWarnings(d);
  EXPECT_EQ(d.warningCount(), 1u) << test::allWarnings(d);
}

TEST(ObjCall, MissingFileWarnsAtTheCallAndParsingContinues) {
  TempDir dir("call-missing");
  auto top = dir.write("top.obj",
                       "v 0 0 0\nv 1 0 0\nv 1 1 0\n"
                       "call nowhere.obj 1 2\n"
                       "f 1 2 3\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(warningsIn(d, "top.obj", 4, "'nowhere.obj' not found"), 1);
  ASSERT_EQ(o.faces.size(), 1u);
  EXPECT_EQ(o.faces[0].loc.line, 5u);
  EXPECT_EQ(o.files.size(), 1u);
  ASSERT_EQ(o.unrenderedStatements.size(), 1u);
  EXPECT_EQ(o.unrenderedStatements[0].keyword, "call");
}

// README, Security: a called file is read only inside the allowed folders, symlinks resolved,
// with a warning saying why; one that is read but has no OBJ statement gets the single warning
// that quotes none of it (as the top-level OBJ does), and is not included.
TEST(ObjCall, CalledFilesStayInsideTheAllowedFoldersAndAreNeverQuoted) {
  TempDir dir("call-confined");
  dir.write("outside.obj", "v 5 5 5\n");
  dir.write("private/notes.txt", "secret line one\nsecret line two\n");
  std::filesystem::create_directories(dir.path() / "scene");
  std::filesystem::create_symlink(dir.path() / "private" / "notes.txt",
                                  dir.path() / "scene" / "pw.obj");
  auto top = dir.write("scene/u.obj",
                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\ncall pw.obj\ncall ../outside.obj\n");
  ObjParseOptions confined;
  confined.threads = 1;
  confined.allowedRoots = {dir.path() / "scene"};
  Diagnostics d;
  ObjData o = parseObjFile(top, d, confined);
  EXPECT_EQ(o.positions.size(), 3u);
  EXPECT_EQ(warningsIn(d, "u.obj", 5, "outside the folders this scene may read"), 1)
      << test::allWarnings(d);
  EXPECT_EQ(warningsIn(d, "u.obj", 6, "outside the folders this scene may read"), 1)
      << test::allWarnings(d);
  EXPECT_EQ(warningsIn(d, "", 0, "secret"), 0) << test::allWarnings(d);
  EXPECT_EQ(d.warningCount(), 2u) << test::allWarnings(d);

  // Anywhere allowed: the outside OBJ is read; the symlinked text is not an OBJ file.
  Diagnostics anywhere;
  ObjParseOptions open;
  open.threads = 1;
  ObjData all = parseObjFile(top, anywhere, open);
  EXPECT_EQ(all.positions.size(), 4u);
  EXPECT_EQ(warningsIn(anywhere, "pw.obj", 0,
                       "not an OBJ file: none of its lines is an OBJ statement; its content is "
                       "not shown (2 line(s) not understood)"),
            1)
      << test::allWarnings(anywhere);
  EXPECT_EQ(warningsIn(anywhere, "", 0, "secret"), 0) << test::allWarnings(anywhere);
  EXPECT_EQ(anywhere.warningCount(), 1u) << test::allWarnings(anywhere);
}

TEST(ObjCall, BaseNameFallbackAndCalledFileListedOnce) {
  TempDir dir("call-base");
  dir.write("piece.obj", "v $1 0 0\n");
  auto top = dir.write("top.obj",
                       "call C:\\models\\piece.obj 1\n"
                       "call piece.obj 2\n"
                       "call ./piece.obj 3\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(d.warningCount(), 0u);
  ASSERT_EQ(o.positions.size(), 3u);
  EXPECT_EQ(o.positions[0].x, 1.0f);
  EXPECT_EQ(o.positions[2].x, 3.0f);
  EXPECT_EQ(o.files.size(), 2u);
}

// The called file is found by the asset search (§4.10), as textures and libraries are: a name
// that differs only in case from the file on disk still finds it. Quotes group a name with blanks.
TEST(ObjCall, CaseInsensitiveAndQuotedNames) {
  TempDir dir("call-search");
  dir.write("Parts/Piece.OBJ", "v $1 0 0\n");
  dir.write("two words.obj", "v $1 1 0\n");
  auto top = dir.write("top.obj",
                       "call parts/piece.obj 1\n"
                       "call \"two words.obj\" 2\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(d.warningCount(), 0u);
  ASSERT_EQ(o.positions.size(), 2u);
  EXPECT_EQ(o.positions[0].x, 1.0f);
  EXPECT_EQ(o.positions[1].x, 2.0f);
  ASSERT_EQ(o.files.size(), 3u);
  EXPECT_TRUE(o.files[1].ends_with("Parts/Piece.OBJ")) << o.files[1];
}

TEST(ObjCall, RecursionIsRefused) {
  TempDir dir("call-rec");
  auto a = dir.write("a.obj", "v 0 0 0\ncall b.obj\nv 2 0 0\n");
  dir.write("b.obj", "v 1 0 0\ncall a.obj\n");
  Diagnostics d;
  ObjData o = parseObjFile(a, d, 1);
  EXPECT_EQ(warningsIn(d, "b.obj", 2, "recursive call"), 1);
  ASSERT_EQ(o.positions.size(), 3u);
  EXPECT_EQ(o.positions[1].x, 1.0f);
  EXPECT_EQ(o.positions[2].x, 2.0f);
  // A file may be called again when it is not on the current chain.
  auto c = dir.write("c.obj", "call b2.obj\ncall b2.obj\n");
  dir.write("b2.obj", "v 1 0 0\n");
  Diagnostics d2;
  EXPECT_EQ(parseObjFile(c, d2, 1).positions.size(), 2u);
  EXPECT_EQ(d2.warningCount(), 0u);
}

TEST(ObjCall, DepthLimit) {
  TempDir dir("call-depth");
  for (int i = 1; i <= 20; ++i)
    dir.write(fmt::format("c{}.obj", i), fmt::format("v {} 0 0\ncall c{}.obj\n", i, i + 1));
  auto top = dir.write("top.obj", "call c1.obj\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(o.positions.size(), 16u);  // c1 .. c16
  EXPECT_EQ(warningsIn(d, "c16.obj", 2, "nested deeper than 16"), 1);
  EXPECT_EQ(d.warningCount(), 1u);
}

// Ten calls of a file that makes ten calls of another ... nine levels deep would include the
// leaf 10^9 times: repeated inclusions stop at the limit (256 MiB; 64 KiB here), once warned.
TEST(ObjCall, RepeatedCallsAreBounded) {
  TempDir dir("call-bomb");
  std::string leaf;
  for (int i = 0; i < 128; ++i) leaf += "v 1 2 3\n";  // 1 KiB
  dir.write("l0.obj", leaf);
  for (int k = 1; k <= 9; ++k) {
    std::string calls;
    for (int i = 0; i < 10; ++i) calls += fmt::format("call l{}.obj\n", k - 1);
    dir.write(fmt::format("l{}.obj", k), calls);
  }
  auto top = dir.write("top.obj", "call l9.obj\n");
  setObjRepeatedCallLimitForTesting(64 << 10);
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  setObjRepeatedCallLimitForTesting(0);
  // The first inclusion of l0 is free; each repeat costs its 1 KiB plus 4 KiB for being an
  // inclusion at all, so at most 13 repeats fit in 64 KiB (fewer, as the repeated calls of
  // l1 ... l8 count too), and every inclusion is whole.
  EXPECT_LE(o.positions.size(), 14u * 128u);
  EXPECT_GE(o.positions.size(), 8u * 128u);
  EXPECT_EQ(o.positions.size() % 128u, 0u);
  EXPECT_EQ(countWarnings(d, 0, "repeated calls and call arguments add up to over 65536 bytes"), 1);
  EXPECT_EQ(d.warningCount(), 1u);

  // Ten calls of tiny files nine levels deep: the inclusions' own cost stops the bomb long
  // before its bytes would (the leaf is one triangle), at 65536 / 4096 = 16 repeats at most.
  dir.write("t0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  for (int k = 1; k <= 9; ++k) {
    std::string calls;
    for (int i = 0; i < 10; ++i) calls += fmt::format("call t{}.obj\n", k - 1);
    dir.write(fmt::format("t{}.obj", k), calls);
  }
  setObjRepeatedCallLimitForTesting(64 << 10);
  Diagnostics tiny;
  ObjData t = parseObjFile(dir.write("tiny.obj", "call t9.obj\n"), tiny, 1);
  setObjRepeatedCallLimitForTesting(0);
  EXPECT_LE(t.positions.size(), 17u * 3u);
  EXPECT_GE(t.positions.size(), 3u);
  EXPECT_EQ(tiny.warningCount(), 1u);

  // One call whose argument replaces 2,000 `$1`s: what it adds to the text counts too (a
  // 100 KB argument gave 2 GB of text without a word).
  std::string amp;
  for (int i = 0; i < 2000; ++i) amp += "g $1\n";
  dir.write("amp.obj", amp + "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  setObjRepeatedCallLimitForTesting(64 << 10);
  Diagnostics grown;
  ObjData g =
      parseObjFile(dir.write("grow.obj", "call amp.obj " + std::string(100, 'A') + "\n"), grown, 1);
  setObjRepeatedCallLimitForTesting(0);
  EXPECT_TRUE(g.positions.empty());
  EXPECT_EQ(countWarnings(grown, 1, "repeated calls and call arguments add up to over"), 1)
      << grown.all().size();
  // A short argument is fine.
  Diagnostics fine;
  ObjData f = parseObjFile(dir.write("fine.obj", "call amp.obj A\n"), fine, 1);
  EXPECT_EQ(f.positions.size(), 3u);
  EXPECT_EQ(fine.warningCount(), 0u);
}

TEST(ObjCall, ModAndExtensionlessFilesAreSkipped) {
  TempDir dir("call-mod");
  dir.write("part.mod", "v 0 0 0\n");
  dir.write("part", "v 0 0 0\n");
  auto top = dir.write("top.obj", "call part.mod\ncall part\nv 1 1 1\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_EQ(warningsIn(d, "top.obj", 1, ".mod files"), 1);
  EXPECT_EQ(warningsIn(d, "top.obj", 2, "extension is mandatory"), 1);
  EXPECT_EQ(o.positions.size(), 1u);
}

TEST(ObjCall, CshIsNeverExecuted) {
  TempDir dir("call-csh");
  std::filesystem::path marker = dir.path() / "marker";
  dir.write("part.obj", "csh touch " + marker.string() + "\ncsh -touch $1\n");
  auto top = dir.write(
      "top.obj", "csh touch " + marker.string() + "\ncall part.obj " + marker.string() + "\n");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  EXPECT_FALSE(std::filesystem::exists(marker));
  EXPECT_EQ(warningsIn(d, "top.obj", 1, "never executed"), 1);
  EXPECT_EQ(warningsIn(d, "part.obj", 1, "never executed"), 1);
  EXPECT_EQ(warningsIn(d, "part.obj", 2, "never executed"), 1);
  ASSERT_EQ(o.unrenderedStatements.size(), 4u);
  EXPECT_EQ(o.unrenderedStatements[3].args.back(), marker.string());  // substituted
}

TEST(ObjCall, ContinuationsAndMissingFinalNewline) {
  TempDir dir("call-cont");
  dir.write("part.obj", "v 1 0 \\\n 0\nv 2 0 0 \\");  // ends inside a continuation
  auto top = dir.write("top.obj", "call \\\n part.obj\nv 3 0 0\nf 1 2 3");
  Diagnostics d;
  ObjData o = parseObjFile(top, d, 1);
  ASSERT_EQ(o.positions.size(), 3u);
  EXPECT_EQ(o.positions[1].x, 2.0f);
  EXPECT_EQ(o.positions[2].x, 3.0f);
  EXPECT_EQ(warningsIn(d, "part.obj", 3, "continuation"), 1);
  ASSERT_EQ(o.faces.size(), 1u);
  EXPECT_EQ(o.faces[0].loc.file, 0u);
  EXPECT_EQ(o.faces[0].loc.line, 4u);
  ASSERT_EQ(o.unrenderedStatements.size(), 1u);
  EXPECT_EQ(o.unrenderedStatements[0].loc.line, 1u);
  EXPECT_EQ(d.warningCount(), 1u);
}

// Same result for any thread count and chunking, including calls near chunk boundaries.
// Warnings come in reading order, for any chunk count: a bad index at line 2 before a parse
// warning at line 5, and the call's own warnings at the call, between the caller's lines
// before and after it, with the called file's warnings at the call too (hostile-input hunt,
// m8: index warnings came after every parse warning, the call's before everything).
TEST(ObjCall, WarningsComeInReadingOrder) {
  TempDir dir("call-order");
  dir.write("part.obj", "v 0 0 0\nfoo\nv 1 $2 0\n");
  std::string top = "v 0 0 0\nf 1 1 -9\nv 1 0 0\nv 0 1 0\nbar 1\ncall\ncall part.obj 1\n";
  for (int i = 0; i < 100; ++i) top += "v 0 0 " + std::to_string(i) + "\n";
  top += "f 1 2 999\nbaz\n";
  auto path = dir.write("top.obj", top);
  auto order = [](const Diagnostics& d) {
    std::vector<std::string> where;
    for (const auto& w : d.all())
      where.push_back(std::filesystem::path(w.file).filename().string() + ":" +
                      std::to_string(w.line));
    return where;
  };
  const std::vector<std::string> expected = {
      "top.obj:2",   "top.obj:5",  "top.obj:6",  "top.obj:7",  // $1 unused
      "part.obj:2",  "part.obj:3", "part.obj:3",               // $2 missing, then 2 coordinates
      "top.obj:108", "top.obj:109"};
  Diagnostics one;
  parseObjFile(path, one, 1);
  EXPECT_EQ(order(one), expected) << test::allWarnings(one);
  setObjChunkSizeForTesting(64);
  Diagnostics many;
  parseObjFile(path, many, 4);
  setObjChunkSizeForTesting(size_t(1) << 20);
  EXPECT_EQ(order(many), expected) << test::allWarnings(many);
}

TEST(ObjCall, ThreadCountIndependent) {
  TempDir dir("call-threads");
  std::string part;
  for (int i = 0; i < 200; ++i)
    part += "v " + std::to_string(i) + " $1 0\nvt 0.5 0.5\nf -1/-1 -2/-1 -3/-1\n";
  part += "usemtl m$1\ns $2\nf 1 2 3\n";
  dir.write("part.obj", part);
  std::string top = "mtllib a.mtl\n";
  for (int k = 0; k < 30; ++k) {
    top += "v 0 0 " + std::to_string(k) + "\nv 1 0 0\nv 0 1 0\nvt 0 0\n";
    top += "f -3/1 -2/1 -1/1\n";
    if (k % 3 == 0)
      top += "call part.obj " + std::to_string(k) + " " + std::to_string(k % 4) + "\n";
    top += "f 1 2 99999\ng g" + std::to_string(k) + "\nf -1 -2 -3\n";
  }
  auto path = dir.write("top.obj", top);

  Diagnostics d1;
  ObjData a = parseObjFile(path, d1, 1);
  setObjChunkSizeForTesting(512);
  Diagnostics d4;
  ObjData b = parseObjFile(path, d4, 4);
  setObjChunkSizeForTesting(size_t(1) << 20);

  EXPECT_GT(a.faces.size(), 2000u);
  EXPECT_EQ(a.files, b.files);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]);
  ASSERT_EQ(a.corners.size(), b.corners.size());
  for (size_t i = 0; i < a.corners.size(); ++i) {
    ASSERT_EQ(a.corners[i].v, b.corners[i].v);
    ASSERT_EQ(a.corners[i].vt, b.corners[i].vt);
  }
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (size_t i = 0; i < a.faces.size(); ++i) {
    ASSERT_EQ(a.faces[i].loc.file, b.faces[i].loc.file);
    ASSERT_EQ(a.faces[i].loc.line, b.faces[i].loc.line);
    ASSERT_EQ(a.faces[i].state.material, b.faces[i].state.material);
    ASSERT_EQ(a.faces[i].state.smoothingGroup, b.faces[i].state.smoothingGroup);
    ASSERT_EQ(a.faces[i].state.groupSet, b.faces[i].state.groupSet);
  }
  EXPECT_EQ(a.materialNames, b.materialNames);
  EXPECT_EQ(a.groupSets, b.groupSets);
  ASSERT_EQ(a.unrenderedStatements.size(), b.unrenderedStatements.size());
  auto da = d1.all(), db = d4.all();
  ASSERT_EQ(da.size(), db.size());
  for (size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].file, db[i].file);
    EXPECT_EQ(da[i].line, db[i].line);
    EXPECT_EQ(da[i].column, db[i].column);
    EXPECT_EQ(da[i].message, db[i].message);
  }
  EXPECT_EQ(countWarnings(d1, 0, "out of range"), 30);
  // 10 calls of 201 faces each carry part.obj's file index
  size_t inPart = fileIndex(a, "part.obj");
  size_t n = 0;
  for (const Face& f : a.faces) n += f.loc.file == inPart;
  EXPECT_EQ(n, 10u * 201u);
}

}  // namespace
}  // namespace illum
