#include "scene/mtl_parser.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "scene/supported_range.h"
#include "scene_test_util.h"

namespace illum {
namespace {

using test::hasWarning;

MtlLibrary parse(std::string_view text, Diagnostics& d) { return parseMtlText(text, "t.mtl", d); }

const MtlMaterial& only(const MtlLibrary& lib) {
  EXPECT_EQ(lib.materials.size(), 1u);
  return lib.materials.front();
}

TEST(MtlParser, ColourForms) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "Ka 0.5\n"
      "Kd 0.1 0.2 0.3\n"
      "Ks xyz 0.5\n"
      "Tf spectral ident.rfl 2\n"
      "Ke 17 12 4\n"
      "Kd 0.4 0.5 0.6\n",  // later statement of the same kind wins
      d);
  const MtlMaterial& m = only(lib);
  ASSERT_TRUE(m.Ka && m.Kd && m.Ks && m.Tf && m.Ke);
  EXPECT_EQ(m.Ka->rgb, Vec3f(0.5f));
  EXPECT_EQ(m.Kd->rgb, Vec3f(0.4f, 0.5f, 0.6f));
  EXPECT_EQ(m.Kd->loc.line, 7u);
  EXPECT_EQ(m.Ks->form, ColorValue::Form::Xyz);
  EXPECT_NEAR(m.Ks->rgb.x, 0.5f, 1e-5);
  EXPECT_NEAR(m.Ks->rgb.y, 0.5f, 1e-5);
  EXPECT_NEAR(m.Ks->rgb.z, 0.5f, 1e-5);
  EXPECT_EQ(m.Ks->written, Vec3f(0.5f));
  EXPECT_EQ(m.Tf->form, ColorValue::Form::Spectral);
  EXPECT_EQ(m.Tf->spectralFile, "ident.rfl");
  EXPECT_EQ(m.Tf->factor, 2.0f);
  EXPECT_EQ(m.Ke->rgb, Vec3f(17, 12, 4));
  EXPECT_TRUE(d.empty());
}

// The exact warning of `line` (its only one), "" when it has none.
std::string warningAt(const Diagnostics& d, int line, int* column = nullptr) {
  std::string found;
  for (const Diagnostic& w : d.all())
    if (w.line == line) {
      EXPECT_EQ(found, "") << "two warnings on line " << line;
      found = w.message;
      if (column) *column = w.column;
    }
  return found;
}

// §2.3 and §5 item 33: illum is an integer 0-10; a value outside 0-10 renders as 2, a float is
// rounded, and either says so at the value (`illum -0.4` became a silent illum 0, `illum 2.5` a
// silent 3). d, Tr and the PBR weights outside [0, 1], a negative Ns and Ni outside 0.001-10
// warn with the value that is used. The record keeps what was written.
// One sign only: "+-0.5" is a bad number as "-+0.5" is, never read as -0.5.
TEST(MtlParser, TwoSignsAreABadNumber) {
  for (const char* value : {"+-0.5", "-+0.5"}) {
    Diagnostics d;
    MtlLibrary lib = parse(std::string("newmtl m\nKd ") + value + " 0.5 0.5\n", d);
    EXPECT_FALSE(only(lib).Kd.has_value()) << value;
    EXPECT_TRUE(hasWarning(d, 2, fmt::format("bad number '{}' in colour; ignored", value)))
        << test::allWarnings(d);
    EXPECT_EQ(d.warningCount(), 1u) << test::allWarnings(d);
  }
}

TEST(MtlParser, OutOfRangeValuesWarnWithWhatIsUsed) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl a\nillum -0.4\n"                                           // 2
      "newmtl b\nillum  2.5\n"                                           // 4
      "newmtl c\nillum 11\n"                                             // 6
      "newmtl e\nillum 2.000000\nd 1\nTr 0\nNs 0\nNi 1.5\nPr 1\nPm 0\n"  // 8-14: valid
      "newmtl f\nd -1\nd -halo 2\nTr 1.5\nNs -5\nPm 2\naniso -0.5\n"     // 16-21
      "newmtl g\nNi -1\nNi 20\nNi 0\nillum 9.6\n",                       // 23-26
      d);
  ASSERT_EQ(lib.materials.size(), 6u);
  int column = 0;
  EXPECT_EQ(warningAt(d, 2, &column), "illum -0.4 is outside 0-10: rendered as illum 2");
  EXPECT_EQ(column, 7);
  EXPECT_EQ(*lib.materials[0].illum, -0.4f);
  EXPECT_EQ(warningAt(d, 4, &column), "illum 2.5 is not an integer: rounded to illum 3");
  EXPECT_EQ(column, 8);
  EXPECT_EQ(warningAt(d, 6), "illum 11 is outside 0-10: rendered as illum 2");
  for (int line = 8; line <= 14; ++line) EXPECT_EQ(warningAt(d, line), "") << line;
  EXPECT_EQ(warningAt(d, 16), "'d' -1 is outside [0, 1]: 0 used");
  EXPECT_EQ(warningAt(d, 17, &column), "'d' 2 is outside [0, 1]: 1 used");
  EXPECT_EQ(column, 9);
  EXPECT_EQ(*lib.materials[4].d, 2.0f);
  EXPECT_EQ(warningAt(d, 18), "'Tr' 1.5 is outside [0, 1]: 1 used");
  EXPECT_EQ(warningAt(d, 19), "'Ns' -5 is negative: 0 used");
  EXPECT_EQ(*lib.materials[4].Ns, -5.0f);
  EXPECT_EQ(warningAt(d, 20), "'Pm' 2 is outside [0, 1]: 1 used");
  EXPECT_EQ(warningAt(d, 21), "'aniso' -0.5 is outside [0, 1]: 0 used");
  EXPECT_EQ(warningAt(d, 23), "'Ni' -1 is negative: read as unset (1, or 1.5 for glass)");
  EXPECT_EQ(warningAt(d, 24), "'Ni' 20 is outside [0.001, 10]: 10 used");
  EXPECT_EQ(warningAt(d, 25), "") << "Ni 0 is the exporters' 'unset'";
  EXPECT_EQ(warningAt(d, 26), "illum 9.6 is not an integer: rounded to illum 10");
  EXPECT_EQ(d.warningCount(), 12u);
  for (const Diagnostic& w : d.all()) EXPECT_EQ(w.category, "mtl-range");
}

TEST(MtlParser, XyzOneIsWhiteAndNegativesClamp) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\nKd xyz 1\nKs -0.5 0.5 1\nKa 1 2\n", d);
  const MtlMaterial& m = only(lib);
  EXPECT_NEAR(m.Kd->rgb.x, 1.0f, 1e-3);
  EXPECT_NEAR(m.Kd->rgb.y, 1.0f, 1e-3);
  EXPECT_NEAR(m.Kd->rgb.z, 1.0f, 1e-3);
  EXPECT_EQ(m.Ks->rgb, Vec3f(0, 0.5f, 1));
  EXPECT_EQ(m.Ks->written, Vec3f(-0.5f, 0.5f, 1));
  EXPECT_TRUE(hasWarning(d, 3, "negative"));
  EXPECT_FALSE(m.Ka.has_value());
  EXPECT_TRUE(hasWarning(d, 4, "1 or 3 numbers"));
}

TEST(MtlParser, XyzOutOfGamutClamps) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\nKd xyz 0 1 0\n", d);
  const Vec3f c = only(lib).Kd->rgb;
  EXPECT_GE(minComponent(c), 0.0f);
  EXPECT_GT(c.y, 1.0f);  // pure Y is far outside Rec.709: R and B clamped
  EXPECT_TRUE(hasWarning(d, 2, "gamut"));
}

// Colours stay finite and within the supported range, with a warning at the value: a Ke of
// 1e20 blacked out a whole image (its samples and the other lights' were beyond the film's
// limit), an xyz of 2e38 overflowed the matrix to inf and NaN, and a spectral factor of nan,
// inf or 1e39 went through without a word.
TEST(MtlParser, ColoursBeyondTheSupportedRangeAreClampedOrIgnoredWithAWarning) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\nKe 1e20 2 3\nKd xyz 2e38\nKs spectral flat.rfl nan\nTf spectral flat.rfl 1e39\n"
      "Ka spectral flat.rfl -2\n",
      d);
  const MtlMaterial& m = only(lib);
  EXPECT_EQ(m.Ke->rgb, Vec3f(kMaxColorComponent, 2, 3));
  EXPECT_TRUE(hasWarning(d, 2,
                         "colour component 1e+20 outside the supported range (at most "
                         "1e+10); clamped"))
      << test::allWarnings(d);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isfinite(m.Kd->rgb[k]));
    EXPECT_LE(m.Kd->rgb[k], kMaxColorComponent);
  }
  EXPECT_TRUE(hasWarning(d, 3, "outside the supported range"));
  EXPECT_FALSE(m.Ks.has_value());
  EXPECT_TRUE(hasWarning(d, 4, "bad spectral factor 'nan'; ignored")) << test::allWarnings(d);
  EXPECT_FALSE(m.Tf.has_value());
  EXPECT_TRUE(hasWarning(d, 5, "bad spectral factor '1e39'; ignored")) << test::allWarnings(d);
  ASSERT_TRUE(m.Ka.has_value());
  EXPECT_EQ(m.Ka->factor, 0.0f);
  EXPECT_TRUE(hasWarning(d, 6, "negative spectral factor clamped to 0"));
}

// Many warnings on one line each get their own column (located from the last one, not from
// the statement's start: 40,000 on one line took 14 s), and a warning after a continued line
// its own line and column.
TEST(MtlParser, ManyWarningsOnOneLineEachHaveTheirColumn) {
  Diagnostics d;
  std::string line = "map_Kd";
  for (int i = 0; i < 3000; ++i) line += " -bogus";
  parse("newmtl m\n" + line + " t.png\nKs 1 1 \\\n 1 1\n", d);
  std::vector<int> columns;
  for (const Diagnostic& w : d.all())
    if (w.message.find("unknown texture option '-bogus'") != std::string::npos) {
      EXPECT_EQ(w.line, 2);
      columns.push_back(w.column);
    }
  // (The first kKeptPerCategory are kept, core/diagnostics.h; the rest counted.)
  ASSERT_EQ(columns.size(), kKeptPerCategory);
  for (size_t i = 0; i < columns.size(); ++i) EXPECT_EQ(columns[i], int(8 + 7 * i)) << i;
  size_t folded = 0;
  for (const auto& [category, count] : d.folded()) folded += count;
  EXPECT_EQ(folded, 3000 - kKeptPerCategory);
  EXPECT_TRUE(hasWarning(d, 4, "extra colour values ignored")) << test::allWarnings(d);
  for (const Diagnostic& w : d.all())
    if (w.message.find("extra colour") != std::string::npos) EXPECT_EQ(w.column, 4);
}

TEST(MtlParser, ScalarsAndDissolve) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl a\nillum 2.000000\nd -halo 0.25\nTr 0.3\nNs 200\nNi 1.5\nsharpness 80\n"
      "map_aat on\nPr 0.4\nPm 0.9\nPs 0.1\nPc 0.2\nPcr 0.3\naniso 0.5\nanisor 0.6\n"
      "newmtl b\nd 0.5\nroughness 0.7\nmetallic 0.8\nNs abc\n",
      d);
  ASSERT_EQ(lib.materials.size(), 2u);
  const MtlMaterial& a = lib.materials[0];
  EXPECT_EQ(*a.illum, 2.0f);
  EXPECT_EQ(*a.d, 0.25f);
  EXPECT_TRUE(a.dHalo);
  EXPECT_EQ(*a.Tr, 0.3f);
  EXPECT_EQ(*a.Ns, 200.0f);
  EXPECT_EQ(*a.Ni, 1.5f);
  EXPECT_EQ(*a.sharpness, 80.0f);
  EXPECT_TRUE(a.mapAat);
  EXPECT_EQ(*a.Pr, 0.4f);
  EXPECT_EQ(*a.Pm, 0.9f);
  EXPECT_EQ(*a.Ps, 0.1f);
  EXPECT_EQ(*a.Pc, 0.2f);
  EXPECT_EQ(*a.Pcr, 0.3f);
  EXPECT_EQ(*a.aniso, 0.5f);
  EXPECT_EQ(*a.anisor, 0.6f);
  const MtlMaterial& b = lib.materials[1];
  EXPECT_EQ(*b.d, 0.5f);
  EXPECT_FALSE(b.dHalo);
  EXPECT_EQ(*b.Pr, 0.7f);
  EXPECT_EQ(*b.Pm, 0.8f);
  EXPECT_FALSE(b.Ns.has_value());
  EXPECT_TRUE(hasWarning(d, 20, "expects a number"));
  EXPECT_EQ(d.warningCount(), 1u);
}

TEST(MtlParser, CaseInsensitiveKeywordsNamesAndPlacement) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "Kd 1 0 0\n"  // before newmtl
      "newmtl chrome  material  \n"
      "ka 0 0 0\nkd 0 0 0\nKS 0.7 0.7 0.7\nILLUM 1\n"
      "newmtl chrome material\n"  // duplicate: first wins
      "Kd 1 1 1\n"
      "newmtl other\n"
      "Kd 0.2\n",
      d);
  ASSERT_EQ(lib.materials.size(), 2u);
  EXPECT_EQ(lib.materials[0].name, "chrome material");
  EXPECT_EQ(lib.materials[0].loc.line, 2u);
  EXPECT_EQ(lib.materials[0].Kd->rgb, Vec3f(0.0f));
  EXPECT_EQ(lib.materials[0].Ks->rgb, Vec3f(0.7f));
  EXPECT_EQ(*lib.materials[0].illum, 1.0f);
  EXPECT_EQ(lib.materials[1].name, "other");
  EXPECT_TRUE(hasWarning(d, 1, "before the first newmtl"));
  EXPECT_TRUE(hasWarning(d, 7, "duplicate material"));
  EXPECT_EQ(d.warningCount(), 2u);
}

TEST(MtlParser, TextureOptionsBeforeTheFileName) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -o 0.5 -s 2 -clamp on -mm 0.1 0.9 -t 0.1 0.2 -blendu off -blendv off -texres 512 "
      "-boost 1 -cc on -colorspace linear tex.png\n"
      "map_Ka -o 1 2 3 -s 4 5 a.png\n"
      "decal -imfchan m d.png\n"
      "bump -bm 2 -imfchan z bump.tga\n",
      d);
  const MtlMaterial& m = only(lib);
  ASSERT_TRUE(m.map_Kd);
  const TextureOptions& o = m.map_Kd->options;
  EXPECT_EQ(m.map_Kd->file, "tex.png");
  EXPECT_EQ(m.map_Kd->keyword, "map_Kd");
  EXPECT_EQ(m.map_Kd->loc.line, 2u);
  EXPECT_EQ(o.offset, Vec3f(0.5f, 0, 0));
  EXPECT_EQ(o.scale, Vec3f(2, 1, 1));
  EXPECT_EQ(o.turbulence, Vec3f(0.1f, 0.2f, 0));
  EXPECT_TRUE(o.clamp);
  EXPECT_FLOAT_EQ(o.mmBase, 0.1f);
  EXPECT_FLOAT_EQ(o.mmGain, 0.9f);
  EXPECT_FALSE(o.blendu);
  EXPECT_FALSE(o.blendv);
  EXPECT_EQ(o.texres, 512);
  EXPECT_EQ(o.boost, 1.0f);
  EXPECT_TRUE(o.colorCorrection);
  EXPECT_EQ(o.colorspace, "linear");
  EXPECT_EQ(o.given,
            (std::vector<std::string>{"-o", "-s", "-clamp", "-mm", "-t", "-blendu", "-blendv",
                                      "-texres", "-boost", "-cc", "-colorspace"}));
  EXPECT_EQ(m.map_Ka->options.offset, Vec3f(1, 2, 3));
  EXPECT_EQ(m.map_Ka->options.scale, Vec3f(4, 5, 1));
  EXPECT_EQ(m.decal->options.imfchan, 'm');
  EXPECT_EQ(m.bump->options.bumpMultiplier, 2.0f);
  EXPECT_EQ(m.bump->options.imfchan, 'z');
  EXPECT_TRUE(d.empty());
}

TEST(MtlParser, OptionsAfterTheFileNameSpacesQuotesBackslashes) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "bump tex.png -bm 0.2\n"
      "map_Kd my texture.png\n"
      "map_Ks \"quoted name.png\" -o -0.5\n"
      "map_Ke C:\\textures\\glow.png\n"
      "map_d tex#1.png # a comment\n",
      d);
  const MtlMaterial& m = only(lib);
  EXPECT_EQ(m.bump->file, "tex.png");
  EXPECT_FLOAT_EQ(m.bump->options.bumpMultiplier, 0.2f);
  EXPECT_EQ(m.map_Kd->file, "my texture.png");
  EXPECT_EQ(m.map_Ks->file, "quoted name.png");
  EXPECT_EQ(m.map_Ks->options.offset, Vec3f(-0.5f, 0, 0));
  EXPECT_EQ(m.map_Ke->file, "C:/textures/glow.png");
  EXPECT_EQ(m.map_d->file, "tex#1.png");
  EXPECT_TRUE(d.empty());
}

TEST(MtlParser, BadOptionArgumentsWarnAndKeepTheMap) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -clamp maybe tex.png\n"
      "map_Ka -o -imfchan q a.png\n"
      "map_Ks -bm x -frob s.png\n"
      "map_Ns\n",
      d);
  const MtlMaterial& m = only(lib);
  EXPECT_EQ(m.map_Kd->file, "tex.png");  // the bad argument is -clamp's, dropped with it
  EXPECT_FALSE(m.map_Kd->options.clamp);
  EXPECT_EQ(m.map_Ka->file, "a.png");
  EXPECT_EQ(m.map_Ka->options.imfchan, 0);
  EXPECT_EQ(m.map_Ks->file, "s.png");
  EXPECT_FALSE(m.map_Ns.has_value());
  EXPECT_TRUE(hasWarning(d, 2, "-clamp expects on|off"));
  EXPECT_TRUE(hasWarning(d, 3, "-o expects 1 to 3 numbers"));
  EXPECT_TRUE(hasWarning(d, 3, "-imfchan"));
  EXPECT_TRUE(hasWarning(d, 4, "-bm expects a number"));
  EXPECT_TRUE(hasWarning(d, 4, "unknown texture option '-frob'"));
  EXPECT_TRUE(hasWarning(d, 5, "without a file name"));
  for (const auto& w : d.all())
    if (w.line == 2) {
      EXPECT_EQ(w.column, 8);
    }
}

// An option takes as many tokens as the spec gives it (§2.7, §5 item 71): a malformed value is
// that option's argument, warned about at the option and dropped with it, and the map keeps
// the rest of the line as its file name. `-o nan ramp.pfm` read the map 'nan ramp.pfm' (lost)
// while the warning said only the option was ignored; `-o` with a fourth number said nothing;
// `refl -type weird f` also warned "'refl' without -type". One warning per line.
TEST(MtlParser, ABadOptionValueIsTheOptionsArgumentNotTheFileName) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -o nan ramp.pfm\n"         // 2
      "map_Ka -s inf ramp.pfm\n"         // 3
      "map_Ks -mm nan 1 ramp.pfm\n"      // 4
      "map_Ns -clamp maybe ramp.pfm\n"   // 5
      "map_d -t nan ramp.pfm\n"          // 6
      "bump -bm nan ramp.pfm\n"          // 7
      "norm -bm inf ramp.pfm\n"          // 8
      "decal -o 0.5 0 0 0 f\n"           // 9: the spec's -o u v w, then the file name
      "refl -type weird f\n"             // 10
      "map_Ke -o 1e99 -1e99 ramp.pfm\n"  // 11: beyond float, still numbers
      "map_Pr -clamp tex.png\n"          // 12: the file name is never an argument
      "map_Pm 2.5\n"                     // 13: a file name that looks like a number
      "map_Ps -o 1 2 3 4\n"              // 14
      "map_ORM tex.png -imfchan rgb\n",  // 15: options after the name (§4.3)
      d);
  const MtlMaterial& m = only(lib);
  int column = 0;
  EXPECT_EQ(warningAt(d, 2, &column),
            "map_Kd: option -o expects 1 to 3 numbers, not 'nan'; ignored");
  EXPECT_EQ(column, 8);
  EXPECT_EQ(warningAt(d, 3), "map_Ka: option -s expects 1 to 3 numbers, not 'inf'; ignored");
  EXPECT_EQ(warningAt(d, 4), "map_Ks: option -mm expects base gain; ignored");
  EXPECT_EQ(warningAt(d, 5, &column), "map_Ns: option -clamp expects on|off, not 'maybe'; ignored");
  EXPECT_EQ(column, 8);
  EXPECT_EQ(warningAt(d, 6), "map_d: option -t expects 1 to 3 numbers, not 'nan'; ignored");
  EXPECT_EQ(warningAt(d, 7, &column), "bump: option -bm expects a number, not 'nan'; ignored");
  EXPECT_EQ(column, 6);
  EXPECT_EQ(warningAt(d, 8), "norm: option -bm expects a number, not 'inf'; ignored");
  EXPECT_EQ(warningAt(d, 9, &column),
            "decal: option -o takes at most 3 numbers: '0' starts the file name");
  EXPECT_EQ(column, 18);
  EXPECT_EQ(warningAt(d, 10, &column),
            "refl: option -type expects sphere|cube_top|cube_bottom|cube_front|cube_back|"
            "cube_left|cube_right; ignored: sphere assumed (§2.10)");
  EXPECT_EQ(column, 12);
  EXPECT_EQ(warningAt(d, 11), "map_Ke: option -o expects 1 to 3 numbers, not '1e99'; ignored");
  EXPECT_EQ(warningAt(d, 12), "map_Pr: option -clamp expects on|off; ignored");
  EXPECT_EQ(warningAt(d, 13), "");
  EXPECT_EQ(warningAt(d, 14, &column),
            "map_Ps: option -o takes at most 3 numbers: '4' starts the file name");
  EXPECT_EQ(column, 17);
  EXPECT_EQ(warningAt(d, 15, &column), "map_ORM: option -imfchan expects r|g|b|m|l|z; ignored");
  EXPECT_EQ(column, 26);
  EXPECT_EQ(d.warningCount(), 13u) << test::allWarnings(d);

  for (const auto* map :
       {&m.map_Kd, &m.map_Ka, &m.map_Ks, &m.map_Ns, &m.map_d, &m.bump, &m.norm, &m.map_Ke}) {
    ASSERT_TRUE(map->has_value());
    EXPECT_EQ((*map)->file, "ramp.pfm") << (*map)->keyword;
    EXPECT_TRUE((*map)->options.given.empty()) << (*map)->keyword;
  }
  EXPECT_EQ(m.map_Kd->options.offset, Vec3f(0.0f));
  EXPECT_EQ(m.map_Ka->options.scale, Vec3f(1.0f));
  EXPECT_EQ(m.map_Ks->options.mmGain, 1.0f);
  EXPECT_FALSE(m.map_Ns->options.clamp);
  EXPECT_EQ(m.bump->options.bumpMultiplier, 1.0f);
  EXPECT_EQ(m.decal->file, "0 f");
  EXPECT_EQ(m.decal->options.offset, Vec3f(0.5f, 0, 0));
  ASSERT_TRUE(m.reflSphere.has_value());
  EXPECT_EQ(m.reflSphere->file, "f");
  EXPECT_EQ(m.map_Pr->file, "tex.png");
  EXPECT_EQ(m.map_Pm->file, "2.5");
  EXPECT_EQ(m.map_Ps->file, "4");
  EXPECT_EQ(m.map_Ps->options.offset, Vec3f(1, 2, 3));
  EXPECT_EQ(m.map_ORM->file, "tex.png");
}

// Huge finite -s -t -mm values gave NaN or Inf pixels without a word: beyond ±1e4 (-s, -t) and
// ±1e6 (-mm) they are clamped with a warning at the value. -o has no limit (a tiled map's
// offset is taken modulo 1 when the map is built, a clamped map's is harmless): the record
// keeps it as written.
// The statement's last token, with no file name before it, is the file name even when it
// starts with '-' (spec §5 item 71: a texture statement names its file), unless it is an
// option's own name; an unknown option before it is still one.
TEST(MtlParser, ALastTokenStartingWithADashIsTheFileName) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -x.png\n"            // 2
      "map_Ks -bogus -y.png\n"     // 3
      "map_Ka -clamp\n"            // 4: no file
      "map_d -s 2 2 -dash.png\n",  // 5
      d);
  const MtlMaterial& m = only(lib);
  ASSERT_TRUE(m.map_Kd.has_value());
  EXPECT_EQ(m.map_Kd->file, "-x.png");
  ASSERT_TRUE(m.map_Ks.has_value());
  EXPECT_EQ(m.map_Ks->file, "-y.png");
  EXPECT_TRUE(hasWarning(d, 3, "unknown texture option '-bogus' ignored")) << test::allWarnings(d);
  EXPECT_FALSE(m.map_Ka.has_value());
  EXPECT_TRUE(hasWarning(d, 4, "without a file name")) << test::allWarnings(d);
  ASSERT_TRUE(m.map_d.has_value());
  EXPECT_EQ(m.map_d->file, "-dash.png");
  EXPECT_EQ(m.map_d->options.scale, Vec3f(2, 2, 1));
  EXPECT_FALSE(hasWarning(d, 2, "unknown")) << test::allWarnings(d);
}

// A scalar beyond float's range, inf or nan is said to be an unusable number, not "not a
// number" (hostile-input hunt, m5); a word is still not a number.
TEST(MtlParser, AnUnusableNumberIsToldFromAWord) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\nNs 1e39\nNi inf\nPr nan\nNs abc\n", d);
  const MtlMaterial& m = only(lib);
  EXPECT_FALSE(m.Ns.has_value());
  EXPECT_FALSE(m.Ni.has_value());
  EXPECT_EQ(
      warningAt(d, 2),
      "'Ns' expects a finite number within float's range (about 3.4e38), not '1e39'; ignored");
  EXPECT_EQ(warningAt(d, 3),
            "'Ni' expects a finite number within float's range (about 3.4e38), not 'inf'; ignored");
  EXPECT_NE(warningAt(d, 4).find("not 'nan'"), std::string::npos) << warningAt(d, 4);
  EXPECT_EQ(warningAt(d, 5), "'Ns' expects a number; ignored");
}

// As in OBJ files: a comment ending in '\' swallows the next line, and says so.
TEST(MtlParser, ACommentEndingInABackslashSaysItSwallowsTheNextLine) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\n# C:\\tex\\\nKd 1 0 0\nKs 0.5 0.5 0.5\n", d);
  const MtlMaterial& m = only(lib);
  EXPECT_FALSE(m.Kd.has_value());
  EXPECT_TRUE(m.Ks.has_value());
  EXPECT_EQ(warningAt(d, 3),
            "this line continues the comment before it, which ends in '\\', and is not read "
            "(obj-mtl-spec.md §1.1)");
  EXPECT_EQ(d.warningCount(), 1u);
  // A continuation into an empty line loses nothing, and says nothing.
  Diagnostics quiet;
  parse("newmtl m\n# C:\\tex\\\n\nKd 1 0 0\n", quiet);
  EXPECT_TRUE(quiet.empty());
}

TEST(MtlParser, HugeTextureOptionValuesAreClampedWithAWarning) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -s 1e38 2 ramp.pfm\n"          // 2
      "map_Ka -t 1 -1e38 ramp.pfm\n"         // 3
      "map_Ks -mm 1e38 1 ramp.pfm\n"         // 4
      "decal -mm 0 -1e38 ramp.pfm\n"         // 5
      "map_Ns -o 3e38 3e38 ramp.pfm\n"       // 6
      "map_d -o 1e30 -clamp on ramp.pfm\n",  // 7
      d);
  const MtlMaterial& m = only(lib);
  int column = 0;
  EXPECT_EQ(warningAt(d, 2, &column), "map_Kd: option -s 1e+38 is outside ±10000: 10000 used");
  EXPECT_EQ(column, 11);
  EXPECT_EQ(m.map_Kd->options.scale, Vec3f(1e4f, 2, 1));
  EXPECT_EQ(warningAt(d, 3, &column), "map_Ka: option -t -1e+38 is outside ±10000: -10000 used");
  EXPECT_EQ(column, 13);
  EXPECT_EQ(m.map_Ka->options.turbulence, Vec3f(1, -1e4f, 0));
  EXPECT_EQ(warningAt(d, 4, &column),
            "map_Ks: option -mm base 1e+38 is outside ±1000000: 1000000 used");
  EXPECT_EQ(column, 12);
  EXPECT_EQ(m.map_Ks->options.mmBase, 1e6f);
  EXPECT_EQ(m.map_Ks->options.mmGain, 1.0f);
  EXPECT_EQ(warningAt(d, 5, &column),
            "decal: option -mm gain -1e+38 is outside ±1000000: -1000000 used");
  EXPECT_EQ(column, 13);
  EXPECT_EQ(m.decal->options.mmGain, -1e6f);
  EXPECT_EQ(warningAt(d, 6), "");
  EXPECT_EQ(m.map_Ns->options.offset, Vec3f(3e38f, 3e38f, 0));
  EXPECT_EQ(warningAt(d, 7), "");
  EXPECT_EQ(d.warningCount(), 4u) << test::allWarnings(d);
}

// Values the spec bounds were taken silently: -boost (>= 0), sharpness (0-1000), a zero -s u or
// v (the map became one value) and an extra value after `d -halo`. Each warns at the value with
// what is used instead. A zero w is no mistake: images do not use it (spec example 15).
TEST(MtlParser, OutOfRangeBoostSharpnessScaleAndHaloWarn) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Kd -boost -3 ramp.pfm\n"     // 2
      "sharpness -5\n"                  // 3
      "map_Ka -s 0 2 ramp.pfm\n"        // 4
      "map_Ks -s 1.2 1.2 0 ramp.pfm\n"  // 5
      "d -halo 0.2 0.3\n"               // 6
      "map_Ns -s 2 0 ramp.pfm\n"        // 7
      "newmtl n\nsharpness 2000\n",     // 8-9
      d);
  ASSERT_EQ(lib.materials.size(), 2u);
  const MtlMaterial& m = lib.materials[0];
  int column = 0;
  EXPECT_EQ(warningAt(d, 2, &column), "map_Kd: option -boost -3 is negative: 0 used");
  EXPECT_EQ(column, 15);
  EXPECT_EQ(m.map_Kd->options.boost, 0.0f);
  EXPECT_EQ(warningAt(d, 3, &column), "'sharpness' -5 is outside [0, 1000]: 0 used");
  EXPECT_EQ(column, 11);
  EXPECT_EQ(warningAt(d, 4, &column), "map_Ka: option -s u of 0 makes the map one value: 1 used");
  EXPECT_EQ(column, 11);
  EXPECT_EQ(m.map_Ka->options.scale, Vec3f(1, 2, 1));
  EXPECT_EQ(warningAt(d, 5), "");
  EXPECT_EQ(m.map_Ks->options.scale, Vec3f(1.2f, 1.2f, 0));
  EXPECT_EQ(warningAt(d, 6, &column), "extra arguments to 'd' ignored");
  EXPECT_EQ(column, 13);
  EXPECT_EQ(*m.d, 0.2f);
  EXPECT_TRUE(m.dHalo);
  EXPECT_EQ(warningAt(d, 7), "map_Ns: option -s v of 0 makes the map one value: 1 used");
  EXPECT_EQ(m.map_Ns->options.scale, Vec3f(2, 1, 1));
  EXPECT_EQ(warningAt(d, 9), "'sharpness' 2000 is outside [0, 1000]: 1000 used");
  EXPECT_EQ(d.warningCount(), 6u) << test::allWarnings(d);
}

TEST(MtlParser, AliasesLandInCanonicalSlots) {
  Diagnostics d;
  MtlLibrary lib = parse(
      "newmtl m\n"
      "map_Bump b1.png\nmap_bump b2.png\n"
      "map_disp d.png\nmap_Disp d2.png\n"
      "map_opacity o.png\n"
      "map_Kn n1.png\nmap_normal n2.png\nmap_tangentSpaceNormal n3.png\n"
      "map_roughness r.png\nmap_metallic me.png\nmap_Ps s.png\nmap_RMA rma.png\nmap_ORM orm.png\n"
      "map_Tr tr.png\nKt 0 1 0\nmap_Ke e.png\nmap_Ns ns.png\n"
      "refl -type sphere sky.png\n"
      "refl -type cube_top top.png\nrefl -type cube_left left.png\n"
      "map_ao ao.png\n"
      "specularTint 0.5\n",
      d);
  const MtlMaterial& m = only(lib);
  EXPECT_EQ(m.bump->file, "b2.png");
  EXPECT_EQ(m.bump->keyword, "map_bump");
  EXPECT_EQ(m.disp->file, "d2.png");
  EXPECT_EQ(m.map_d->file, "o.png");
  EXPECT_EQ(m.norm->file, "n3.png");
  EXPECT_EQ(m.map_Pr->file, "r.png");
  EXPECT_EQ(m.map_Pm->file, "me.png");
  EXPECT_EQ(m.map_Ps->file, "s.png");
  EXPECT_EQ(m.map_RMA->file, "rma.png");
  EXPECT_EQ(m.map_ORM->file, "orm.png");
  EXPECT_EQ(m.map_Tr->file, "tr.png");
  EXPECT_EQ(m.Tf->rgb, Vec3f(0, 1, 0));
  EXPECT_EQ(m.map_Ke->file, "e.png");
  EXPECT_EQ(m.map_Ns->file, "ns.png");
  EXPECT_EQ(m.reflSphere->file, "sky.png");
  EXPECT_EQ(m.reflCube[0]->file, "top.png");
  EXPECT_EQ(m.reflCube[4]->file, "left.png");
  EXPECT_FALSE(m.reflCube[1].has_value());
  ASSERT_EQ(m.otherStatements.size(), 2u);
  EXPECT_EQ(m.otherStatements[1].keyword, "specularTint");
  EXPECT_EQ(m.otherStatements[1].args, (std::vector<std::string>{"0.5"}));
  EXPECT_TRUE(hasWarning(d, 23, "unknown statement 'specularTint'"));
  EXPECT_EQ(d.all().back().category, "mtl-unknown:specularTint");
}

TEST(MtlParser, MapReflWithoutTypeIsSphere) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\nmap_refl metal.png\nrefl env.png\n", d);
  EXPECT_EQ(only(lib).reflSphere->file, "env.png");
  EXPECT_TRUE(hasWarning(d, 3, "without -type"));
  // map_refl is refl's sphere too (an alias): the second replaces the first, which is said.
  EXPECT_TRUE(hasWarning(d, 3,
                         "a second 'refl -type sphere' in material 'm' replaces the one at "
                         "line 2 ('metal.png'"));
  EXPECT_EQ(d.warningCount(), 2u);
}

TEST(MtlParser, PcAndPcrAreDistinct) {
  Diagnostics d;
  MtlLibrary lib = parse("newmtl m\nPcr 0.25\n", d);
  EXPECT_FALSE(only(lib).Pc.has_value());
  EXPECT_EQ(*only(lib).Pcr, 0.25f);
}

TEST(MtlParser, LexicalRulesShared) {
  Diagnostics d;
  MtlLibrary lib = parse("\xEF\xBB\xBFnewmtl m\r\n\tKd 0.1 \\\r\n 0.2 0.3 # c\r\n", d);
  EXPECT_EQ(only(lib).Kd->rgb, Vec3f(0.1f, 0.2f, 0.3f));
  EXPECT_TRUE(d.empty());
}

}  // namespace
}  // namespace illum
