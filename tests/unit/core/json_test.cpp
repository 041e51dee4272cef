#include "core/json.h"

#include <gtest/gtest.h>

namespace illum {
namespace {

TEST(Json, ParsesWritesAndReadsBack) {
  Json j;
  ASSERT_EQ(
      Json::parse(R"({"a": [1, 2.5, "x\n\u00e9"], "b": {"c": true, "d": null}, "e": "inf"})", j),
      "");
  ASSERT_TRUE(j.isObject());
  ASSERT_EQ(j.find("a")->items().size(), 3u);
  EXPECT_EQ(j.find("a")->items()[1].number(), 2.5);
  EXPECT_EQ(j.find("a")->items()[2].string(), "x\n\xc3\xa9");
  EXPECT_TRUE(j.find("b")->find("c")->boolean());
  EXPECT_TRUE(j.find("b")->find("d")->isNull());
  EXPECT_TRUE(std::isinf(j.find("e")->number()));
  EXPECT_EQ(j.find("nothing"), nullptr);
  Json again;
  ASSERT_EQ(Json::parse(j.dump(), again), "");
  EXPECT_EQ(again.dump(), j.dump());
  // Member order is kept; set and erase.
  j["z"] = 1e-4;
  j.erase("a");
  EXPECT_EQ(j.members().front().first, "b");
  EXPECT_EQ(j.members().back().first, "z");
  EXPECT_NE(j.dump().find("\"z\": 0.0001"), std::string::npos) << j.dump();
  Json nan = Json(NAN);
  EXPECT_EQ(nan.dump(), "\"nan\"\n");
}

TEST(Json, ErrorsSayWhere) {
  Json j;
  EXPECT_EQ(Json::parse("{\n  \"a\": 1,\n  \"b\" 2\n}", j), "line 3, column 7: expected ':'");
  EXPECT_NE(Json::parse("[1, 2", j), "");
  EXPECT_NE(Json::parse("{\"a\": tru}", j), "");
  EXPECT_NE(Json::parse("\"unterminated", j), "");
  EXPECT_NE(Json::parse("1 2", j), "");
  EXPECT_NE(Json::parse("nan", j), "");
}

}  // namespace
}  // namespace illum
