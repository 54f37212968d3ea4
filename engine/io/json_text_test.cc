#include "engine/io/json_text.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skywatch {
namespace {

TEST(DumpJson, NeverThrowsOnInvalidUtf8) {
  const nlohmann::json doc = {{"error", std::string("bad \xFF\xFE byte")}};
  EXPECT_THROW((void)doc.dump(), nlohmann::json::type_error);  // the crash class
  const std::string text = DumpJson(doc);
  EXPECT_TRUE(IsValidUtf8(text));
  EXPECT_EQ(text, "{\"error\":\"bad \xEF\xBF\xBD\xEF\xBF\xBD byte\"}");
  EXPECT_EQ(DumpJson(nlohmann::json{{"a", 1}}, 2), "{\n  \"a\": 1\n}");
}

TEST(ParseJson, NamesTheSourceAndNeverEchoesInvalidBytes) {
  EXPECT_EQ(ParseJson("{\"a\": [1, 2]}", "body")["a"][1], 2);
  try {
    (void)ParseJson("{\"name\": \"x\xFF\"}", "request body");
    FAIL() << "accepted invalid UTF-8";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "request body: not valid UTF-8 (byte 11)");
  }
  try {
    (void)ParseJson("{\"name\": ", "rig.json");
    FAIL() << "accepted truncated JSON";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("rig.json: invalid JSON: ", 0), 0u) << what;
    EXPECT_TRUE(IsValidUtf8(what));
  }
  EXPECT_THROW((void)ParseJson("[1e999]", "big"), InputError);
}

}  // namespace
}  // namespace skywatch
