// Diagnostics as printed: in file order and by line, whatever order the parsers added them in.
#include "core/diagnostics.h"

#include <gtest/gtest.h>

#include <map>
#include <sstream>

namespace illum {
namespace {

TEST(Diagnostics, PrintedInFileOrderByLine) {
  Diagnostics d;
  d.warn("a.obj", 20, 1, "twenty");
  d.warn("a.mtl", 3, 1, "mtl three");
  d.warn("a.obj", 11, 4, "eleven, column four");
  d.warn("no file, first");
  d.warn("a.obj", 11, 2, "eleven, column two");
  d.warn("a.mtl", 1, 1, "mtl one");
  d.warn("no file, second");
  std::ostringstream out;
  d.print(out);
  EXPECT_EQ(out.str(),
            "a.obj:11:2: warning: eleven, column two\n"
            "a.obj:11:4: warning: eleven, column four\n"
            "a.obj:20:1: warning: twenty\n"
            "a.mtl:1:1: warning: mtl one\n"
            "a.mtl:3:1: warning: mtl three\n"
            "warning: no file, first\n"
            "warning: no file, second\n");
}

// The first five of a category are the first five in the file; the rest are counted.
TEST(Diagnostics, AFoldedCategoryShowsItsFirstLines) {
  Diagnostics d;
  for (int line : {9, 8, 7, 6, 5, 4, 3, 2, 1}) d.warn("m.obj", line, 0, "bad", "obj-syntax");
  std::ostringstream out;
  d.print(out, 5);
  EXPECT_EQ(out.str(),
            "m.obj:1: warning: bad\nm.obj:2: warning: bad\nm.obj:3: warning: bad\n"
            "m.obj:4: warning: bad\nm.obj:5: warning: bad\n"
            "note: 4 more 'obj-syntax' warnings not shown\n");
}

// Past kKeptPerCategory, a category's diagnostics are counted, not kept: memory stays bounded
// for a file of millions of bad lines, and the counts, the warning total and the folded line
// still say how many there were. A merge (addAll) keeps the counts and keeps folding.
TEST(Diagnostics, EachCategoryKeepsItsFirstThousandAndCountsTheRest) {
  Diagnostics d;
  for (int i = 0; i < 2500; ++i)
    d.warn("m.obj", i + 1, 0, "bad " + std::to_string(i), "obj-syntax");
  for (int i = 0; i < 3; ++i) d.warn("m.obj", 9000 + i, 0, "odd", "obj-other");
  const std::vector<Diagnostic> kept = d.all();
  ASSERT_EQ(kept.size(), kKeptPerCategory + 3);
  EXPECT_EQ(kept[kKeptPerCategory - 1].message, "bad 999");  // the first ones, in order
  EXPECT_EQ(d.folded(), (std::map<std::string, size_t>{{"obj-syntax", 1500}}));
  EXPECT_EQ(d.warningCount(), 2503u);
  std::ostringstream out;
  d.print(out, 5);
  EXPECT_NE(out.str().find("note: 2495 more 'obj-syntax' warnings not shown\n"), std::string::npos)
      << out.str();
  EXPECT_EQ(out.str().find("obj-other' warnings"), std::string::npos);

  Diagnostics merged;
  merged.warn("a.mtl", 1, 0, "first", "obj-syntax");
  merged.addAll(d);
  merged.warn("m.obj", 1, 0, "after the merge", "obj-syntax");  // folded: the category is full
  EXPECT_EQ(merged.all().size(), kKeptPerCategory + 3);
  EXPECT_EQ(merged.folded().at("obj-syntax"), 1502u);
  EXPECT_EQ(merged.warningCount(), 2505u);
  Diagnostics copy = merged;
  EXPECT_EQ(copy.folded(), merged.folded());
  EXPECT_EQ(copy.warningCount(), merged.warningCount());

  // Diagnostics without a category are not folded by category; past kKeptTotal in all,
  // everything is (a file can make a category per line: "obj-unknown:" and its keyword).
  Diagnostics plain;
  for (int i = 0; i < 1200; ++i) plain.warn("x");
  EXPECT_EQ(plain.all().size(), 1200u);
  Diagnostics many;
  for (size_t i = 0; i < kKeptTotal + 50; ++i)
    many.warn("m.obj", int(i + 1), 0, "unknown", "obj-unknown:k" + std::to_string(i));
  EXPECT_EQ(many.all().size(), kKeptTotal);
  EXPECT_EQ(many.warningCount(), kKeptTotal + 50);
  size_t folded = 0;
  for (const auto& [category, count] : many.folded()) folded += count;
  EXPECT_EQ(folded, 50u);
}

}  // namespace
}  // namespace illum
