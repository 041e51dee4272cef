// Warnings never echo the content of a file that is not what it was read as (reliability
// issue #11, defect 5): a passwd-like or binary file named by mtllib, or given as the OBJ,
// gets one warning that quotes none of it; quotes from real OBJ/MTL files are capped at
// kMaxQuotedChars characters with control and non-UTF-8 bytes escaped.
#include <gtest/gtest.h>

#include "core/diagnostics.h"
#include "scene/model.h"
#include "scene/mtl_parser.h"
#include "scene/obj_parser.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::countWarnings;

const char* kPasswd =
    "root:x:0:0:root:/root:/bin/bash\n"
    "daemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n"
    "alice:x:1000:1000:Alice Secret,,,:/home/alice:/bin/bash\n";

std::string binaryBlob() {
  std::string b =
      "\x7f"
      "ELF\x02\x01\x01";
  for (int i = 0; i < 3000; ++i) b.push_back(char((i * 37 + 11) & 0xff));
  b += "\nsecret_token_12345 here\n";
  return b;
}

// Every printed diagnostic, as the user would see it.
std::string printed(const Diagnostics& d) {
  std::string all;
  for (const Diagnostic& x : d.all()) all += Diagnostics::format(x) + "\n";
  return all;
}

TEST(Quoting, ExcerptCapsAndEscapes) {
  EXPECT_EQ(excerpt("Kd"), "Kd");
  EXPECT_EQ(excerpt(std::string(100, 'a')), std::string(60, 'a') + "...");
  EXPECT_EQ(excerpt(std::string(60, 'a')), std::string(60, 'a'));
  EXPECT_EQ(excerpt("a\x01"
                    "b\x7f"),
            "a\\x01b\\x7f");
  EXPECT_EQ(excerpt("caf\xc3\xa9"), "caf\xc3\xa9");       // UTF-8 kept
  EXPECT_EQ(excerpt("x\xc3(y"), "x\\xc3(y");              // a broken sequence is escaped
  EXPECT_EQ(excerpt("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(excerpt("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(excerpt("abcdef", 3), "abc...");
  EXPECT_EQ(excerpt("a\xc2\x9b"
                    "b"),
            "a\\xc2\\x9bb");  // a C1 control (CSI), which terminals may obey
  EXPECT_EQ(printable(std::string(100, 'a') + "\x1b"), std::string(100, 'a') + "\\x1b");
}

// Every diagnostic is printable whoever wrote it: a message that quotes a name without
// excerpt() still cannot carry an escape sequence or bytes that are not UTF-8.
TEST(Quoting, DiagnosticsStoreOnlyPrintableText) {
  Diagnostics d;
  d.warn("f\x1b.obj", 3, 1, "material '\x1b[31mred' \xff", "cat\x01");
  const Diagnostic w = d.all()[0];
  EXPECT_EQ(w.file, "f\\x1b.obj");
  EXPECT_EQ(w.message, "material '\\x1b[31mred' \\xff");
  EXPECT_EQ(w.category, "cat\\x01");
  EXPECT_EQ(printed(d), "f\\x1b.obj:3:1: warning: material '\\x1b[31mred' \\xff\n");
}

// The names an OBJ and its MTL give (groups, usemtl, mtllib, materials, texture paths) reach
// the warnings escaped: the repro's `usemtl \x1b[31mred` put a raw ESC on the terminal.
TEST(Quoting, NamesFromFilesAreEscapedInWarnings) {
  testing::TempDir dir("quote-names");
  dir.write("n.mtl", "newmtl m\x07\nKd 1 1 1\nmap_Kd tex\x1b]0;x.png\n");
  auto obj = dir.write("n.obj",
                       "mtllib gone\x1b[2J.mtl\nmtllib n.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                       "g \xff\xfe\x01"
                       "bad\nusemtl \x1b[31mred\nf 1 2 3\nusemtl m\x07\nf 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  EXPECT_EQ(m.mesh.triangleCount(), 2u);
  const std::string out = printed(d);
  for (char c : out) EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << out;
  for (const char* shown :
       {"'\\x1b[31mred' is not defined", "'gone\\x1b[2J.mtl' not found", "tex\\x1b]0;x.png"})
    EXPECT_NE(out.find(shown), std::string::npos) << shown << "\n" << out;
}

TEST(Quoting, PasswdAndBinaryFilesUsedAsMtllibAreNotEchoed) {
  testing::TempDir dir("quote-mtllib");
  dir.write("passwd.mtl", kPasswd);
  dir.write("blob.mtl", binaryBlob());
  auto obj = dir.write("s.obj",
                       "mtllib passwd.mtl\nmtllib blob.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  Diagnostics d;
  Model m = loadModel(obj, {}, d);
  EXPECT_EQ(m.mesh.triangleCount(), 1u);
  const std::string out = printed(d);
  for (const char* secret :
       {"root:x", "daemon", "alice", "Secret", "/bin/bash", "ELF", "secret_token"})
    EXPECT_EQ(out.find(secret), std::string::npos) << secret << " echoed in:\n" << out;
  EXPECT_EQ(countWarnings(d, 0, "not an MTL library: it defines no material"), 2) << out;
  EXPECT_EQ(d.warningCount(), 2u) << out;
  for (const Diagnostic& x : d.all()) EXPECT_EQ(x.category, "mtl-not-mtl");
}

TEST(Quoting, APasswdFileAsTheObjIsNotEchoed) {
  testing::TempDir dir("quote-obj");
  auto obj = dir.write("passwd.obj", kPasswd);
  auto bin = dir.write("blob.obj", binaryBlob());
  for (const auto& path : {obj, bin}) {
    Diagnostics d;
    ObjData o = parseObjFile(path, d, 1);
    EXPECT_TRUE(o.positions.empty());
    const std::string out = printed(d);
    for (const char* secret : {"root:x", "daemon", "alice", "/bin/bash", "ELF", "secret_token"})
      EXPECT_EQ(out.find(secret), std::string::npos) << secret << " echoed in:\n" << out;
    EXPECT_EQ(countWarnings(d, 0, "not an OBJ file: none of its lines is an OBJ statement"), 1)
        << out;
    EXPECT_EQ(d.warningCount(), 1u) << out;
  }
}

TEST(Quoting, RealFilesQuoteAtMostSixtyCharacters) {
  const std::string longWord(500, 'q');
  Diagnostics d;
  MtlLibrary lib =
      parseMtlText("newmtl m\n" + longWord + " 1 2 3\nKd 1 \x01\x02zz 0\n", "m.mtl", d);
  ASSERT_EQ(lib.materials.size(), 1u);
  ASSERT_EQ(d.warningCount(), 2u) << printed(d);
  const Diagnostic unknown = d.all()[0];
  EXPECT_NE(unknown.message.find("'" + std::string(60, 'q') + "...'"), std::string::npos)
      << unknown.message;
  EXPECT_EQ(unknown.message.find(std::string(61, 'q')), std::string::npos);
  EXPECT_LE(unknown.category.size(), 80u);
  EXPECT_NE(d.all()[1].message.find("\\x01\\x02zz"), std::string::npos) << d.all()[1].message;

  Diagnostics o;
  ObjData obj = parseObjText("v 0 0 0\n" + longWord + "\n", "o.obj", o, 1);
  EXPECT_EQ(obj.positions.size(), 1u);
  ASSERT_EQ(o.warningCount(), 1u);
  EXPECT_NE(o.all()[0].message.find(std::string(60, 'q') + "..."), std::string::npos);
  EXPECT_EQ(o.all()[0].message.find(std::string(61, 'q')), std::string::npos);
}

}  // namespace
}  // namespace illum
