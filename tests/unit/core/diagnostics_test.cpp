// Diagnostics as printed: in file order and by line, whatever order the parsers added them in.
#include "core/diagnostics.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace illum
