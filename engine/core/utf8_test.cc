#include "engine/core/utf8.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skywatch {
namespace {

TEST(Utf8, AcceptsWellFormedText) {
  EXPECT_TRUE(IsValidUtf8(""));
  EXPECT_TRUE(IsValidUtf8("plain ascii"));
  EXPECT_TRUE(IsValidUtf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x9B\xB8"));  // e-acute, euro, UFO
  EXPECT_TRUE(IsValidUtf8("\xF4\x8F\xBF\xBF"));                           // U+10FFFF
}

TEST(Utf8, FindsTheFirstIllFormedByte) {
  EXPECT_EQ(FirstInvalidUtf8("ab\xFF"), 2u);
  EXPECT_EQ(FirstInvalidUtf8("\xC3"), 0u);              // truncated sequence
  EXPECT_EQ(FirstInvalidUtf8("x\xC0\xAF"), 1u);         // overlong '/'
  EXPECT_EQ(FirstInvalidUtf8("\xE0\x80\xAF"), 0u);      // overlong 3-byte
  EXPECT_EQ(FirstInvalidUtf8("ok\xED\xA0\x80"), 2u);    // UTF-16 surrogate
  EXPECT_EQ(FirstInvalidUtf8("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(FirstInvalidUtf8("\xE2\x82"), 0u);          // cut short
  EXPECT_EQ(FirstInvalidUtf8("\xE2\x82\xAC\x80"), 3u);  // stray continuation
}

TEST(Utf8, SanitizeReplacesEachBadByte) {
  EXPECT_EQ(SanitizeUtf8("a\xFF"
                         "b"),
            "a\xEF\xBF\xBD"
            "b");
  EXPECT_EQ(SanitizeUtf8("\xC3\xA9"), "\xC3\xA9");
  EXPECT_TRUE(IsValidUtf8(SanitizeUtf8("\xF0\x9F\x9B")));
}

TEST(Utf8, RequireNamesWhatAndWhere) {
  EXPECT_NO_THROW(RequireUtf8("fine", "x"));
  try {
    RequireUtf8("ab\xff", "obs.csv:3");
    FAIL() << "accepted invalid UTF-8";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "obs.csv:3: not valid UTF-8 (byte 2)");
  }
}

}  // namespace
}  // namespace skywatch
