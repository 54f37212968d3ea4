#include "engine/c2/utc_time.h"

#include <gtest/gtest.h>

namespace skywatch::c2 {
namespace {

TEST(UtcTime, ParsesIso8601Utc) {
  EXPECT_EQ(ParseUtcIso8601("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(ParseUtcIso8601("2026-01-01T00:00:00Z"), 1767225600LL * 1000000000LL);
  EXPECT_EQ(ParseUtcIso8601("2026-01-01T00:00:00.25Z"), 1767225600250000000LL);
  EXPECT_EQ(ParseUtcIso8601("2026-01-01T00:00:00.123456789+00:00"), 1767225600123456789LL);
  EXPECT_EQ(ParseUtcIso8601("2024-02-29T23:59:59Z"), 1709251199LL * 1000000000LL);
  for (const char* bad :
       {"", "2026-06-01", "2026-06-01T12:00:00", "2026-06-01T12:00:00+01:00",
        "2026-13-01T00:00:00Z", "2025-02-29T00:00:00Z", "2026-06-01T24:00:00Z",
        "2026-06-01T12:00:00.Z", "2026-06-01T12:00:00.1234567890Z", "2026-06-01 12:00:00Z",
        "1969-12-31T23:59:59Z", "2026-06-01T12:00:00Zjunk", "soon"}) {
    EXPECT_FALSE(ParseUtcIso8601(bad).has_value()) << bad;
  }
}

TEST(UtcTime, FormatsMillisecondsAndRoundTrips) {
  EXPECT_EQ(FormatUtcIso8601Ms(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(FormatUtcIso8601Ms(1767225600250999999LL), "2026-01-01T00:00:00.250Z");
  EXPECT_EQ(FormatUtcIso8601Ms(*ParseUtcIso8601("2024-02-29T23:59:59.999Z")),
            "2024-02-29T23:59:59.999Z");
  EXPECT_EQ(FormatUtcIso8601Ms(UtcAt(*ParseUtcIso8601("2026-06-01T23:59:59Z"), 1.5)),
            "2026-06-02T00:00:00.500Z");
}

}  // namespace
}  // namespace skywatch::c2
