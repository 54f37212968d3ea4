// The site config's "history" section (server/app/history_config.h,
// docs/server.md "Track history"): the defaults are the store's retention
// policy and a pass a minute, as serve ran before the section existed; every
// key maps onto its option; bad values are an InputError naming the file and
// the JSON path.
#include <gtest/gtest.h>

#include "server/app/site_config.h"
#include "tests/server/expect_input_errors.h"

namespace skywatch::server {
namespace {

SiteConfig Demo(const std::string& history) {
  return ParseSiteConfig(
      R"({"source": {"type": "demo"})" + (history.empty() ? "" : ", \"history\": " + history) + "}",
      "site.json", "");
}

TEST(HistoryConfig, DefaultsAreTheStoresPolicyOnceAMinute) {
  const db::RetentionPolicy store;
  for (const SiteConfig& site : {Demo(""), Demo("{}"), DemoSiteConfig()}) {
    EXPECT_EQ(site.history.retention.thin_after_s, store.thin_after_s);
    EXPECT_EQ(site.history.retention.thin_interval_s, store.thin_interval_s);
    EXPECT_EQ(site.history.retention.delete_after_s, store.delete_after_s);
    EXPECT_EQ(site.history.every_s, 60);
  }
}

TEST(HistoryConfig, EveryKeyReachesItsOption) {
  const HistorySettings h =
      Demo(R"({"thin_after_s": 3600, "thin_interval_s": 5, "delete_after_s": 86400,
               "every_s": 10})")
          .history;
  EXPECT_EQ(h.retention.thin_after_s, 3600);
  EXPECT_EQ(h.retention.thin_interval_s, 5);
  EXPECT_EQ(h.retention.delete_after_s, 86400);
  EXPECT_EQ(h.every_s, 10);
  // Thinning later than the default deletion moves the deletion with it.
  EXPECT_EQ(Demo(R"({"thin_after_s": 5184000})").history.retention.delete_after_s, 5184000);
}

TEST(HistoryConfig, BadValuesNameTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"keep_s": 10})", "site.json: history.keep_s: unknown key"},
      {R"({"thin_after_s": -1})", "history.thin_after_s: must be in [0"},
      {R"({"thin_interval_s": 0})", "history.thin_interval_s: must be in [0.01"},
      {R"({"thin_after_s": 100, "delete_after_s": 50})", "history.delete_after_s: must be in [100"},
      {R"({"every_s": 0.5})", "history.every_s: must be in [1"},
      {R"({"every_s": "60"})", "history.every_s: expected a number"},
      {R"([])", "history"},
  };
  skywatch::testing::ExpectInputErrors([](const std::string& section) { Demo(section); }, cases);
}

}  // namespace
}  // namespace skywatch::server
