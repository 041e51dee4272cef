#include "core/json.h"

#include <gtest/gtest.h>

#include "core/utf8.h"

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

// Names and paths come from files: whatever their bytes, what is written is valid JSON and
// UTF-8 (control characters as \u00XX, a byte that is not UTF-8 as the text \xNN).
TEST(Json, WritesValidUtf8WhateverTheStringHolds) {
  const std::string raw =
      "g\xff\xfe\x01"
      "bad \x1b[31mred\x7f \xc2\x9b caf\xc3\xa9 \xc3( \xed\xa0\x80 tab\t";
  Json j = Json::object();
  j["name"] = raw;
  j[raw] = 1;
  const std::string text = j.dump();
  const std::string written = R"("g\\xff\\xfe\u0001bad \u001b[31mred\u007f \u009b caf)"
                              "\xc3\xa9"
                              R"( \\xc3( \\xed\\xa0\\x80 tab\t")";
  EXPECT_NE(text.find(written), std::string::npos) << text;
  for (size_t i = 0; i < text.size();) {
    const Utf8Sequence seq = utf8SequenceAt(text, i);
    ASSERT_GT(seq.length, 0u) << "byte " << i << " of " << text;
    ASSERT_FALSE(isControlCharacter(seq.code) && seq.code != '\n')
        << "byte " << i << " of " << text;
    i += seq.length;
  }
  Json back;
  ASSERT_EQ(Json::parse(text, back), "");
  EXPECT_EQ(back.find("name")->string(),
            "g\\xff\\xfe\x01"
            "bad \x1b[31mred\x7f \xc2\x9b caf\xc3\xa9 \\xc3( \\xed\\xa0\\x80 tab\t");
  EXPECT_EQ(back.members()[1].first, back.find("name")->string());
  // Valid text is written as it is.
  EXPECT_EQ(jsonQuote("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82"),
            "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82\"");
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
