#include "engine/c2/ulid.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>

namespace skywatch::c2 {
namespace {

TEST(Ulid, CrockfordBase32OfTimeAndHash) {
  // The ULID spec's layout: 10 characters of time, 16 of randomness.
  EXPECT_EQ(MakeUlid(0, 0, 0), "00000000000000000000000000");
  EXPECT_EQ(MakeUlid(1, 0, 0).substr(0, 10), "0000000001");
  EXPECT_EQ(MakeUlid(0, 0, 31).substr(16), "000000000Z");
  EXPECT_EQ(MakeUlid(0xFFFFFFFFFFFFULL, 0xFFFF, ~0ULL), "7ZZZZZZZZZZZZZZZZZZZZZZZZZ");
  // 1469918176385 ms is 01ARYZ6S41 (the example of the ULID specification).
  EXPECT_EQ(MakeUlid(1469918176385ULL, 0, 0).substr(0, 10), "01ARYZ6S41");
  const std::regex ulid("[0-7][0-9A-HJKMNP-TV-Z]{25}");  // what Apex's validator takes
  std::set<std::string> ids;
  for (int i = 0; i < 1000; ++i) {
    const std::string id =
        MakeUlid(1767225600000ULL + i, HashIdentity("a", i), HashIdentity("b", i));
    EXPECT_TRUE(std::regex_match(id, ulid)) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 1000u);
}

TEST(Ulid, UuidV4) {
  const std::string u = UuidV4FromSeed("site");
  EXPECT_TRUE(IsLowerCaseUuidV4(u)) << u;
  EXPECT_EQ(u, UuidV4FromSeed("site"));
  EXPECT_NE(u, UuidV4FromSeed("other site"));
  EXPECT_TRUE(IsLowerCaseUuidV4("3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01"));
  EXPECT_FALSE(IsLowerCaseUuidV4("3F2C6A1E-8B7D-4C2A-9E10-5B6F7A8C9D01"));
  EXPECT_FALSE(IsLowerCaseUuidV4("3f2c6a1e-8b7d-1c2a-9e10-5b6f7a8c9d01"));
  EXPECT_FALSE(IsLowerCaseUuidV4("3f2c6a1e-8b7d-4c2a-7e10-5b6f7a8c9d01"));
  EXPECT_FALSE(IsLowerCaseUuidV4("3f2c6a1e8b7d4c2a9e105b6f7a8c9d01"));
}

}  // namespace
}  // namespace skywatch::c2
