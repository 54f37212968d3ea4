// The site config's "evidence" section (server/app/evidence_config.h,
// docs/server.md "Evidence"): the defaults are the engine's and the store's
// as serve ran them before the section existed; every key maps onto its
// option; bad values are an InputError naming the file and the JSON path.
#include <gtest/gtest.h>

#include "server/app/site_config.h"
#include "tests/server/expect_input_errors.h"

namespace skywatch::server {
namespace {

SiteConfig Demo(const std::string& evidence) {
  return ParseSiteConfig(R"({"source": {"type": "demo"})" +
                             (evidence.empty() ? "" : ", \"evidence\": " + evidence) + "}",
                         "site.json", "");
}

TEST(EvidenceConfig, DefaultsAreTheEnginesAndTheStores) {
  const evidence::EvidenceOptions engine;
  const db::MediaRetentionPolicy store;
  const db::IncidentGrouping grouping;
  for (const SiteConfig& site :
       {ParseSiteConfig(R"({"source": {"type": "demo", "cameras": "simulated"}, "evidence": {}})",
                        "s.json", ""),
        Demo(""), DemoSiteConfig()}) {
    const EvidenceSettings& e = site.evidence;
    // The simulated cameras' rings keep every render (no full-size frames
    // to thin).
    EXPECT_EQ(e.recorder.ring.fps, 0);
    EXPECT_EQ(e.recorder.min_box_px, 32);
    EXPECT_EQ(e.recorder.ring.seconds, engine.ring.seconds);
    EXPECT_EQ(e.recorder.ring.max_bytes, engine.ring.max_bytes);
    EXPECT_EQ(e.recorder.pre_s, engine.pre_s);
    EXPECT_EQ(e.recorder.post_s, engine.post_s);
    EXPECT_EQ(e.recorder.clip_max_side, engine.clip_max_side);
    EXPECT_EQ(e.retention.max_age_s, store.max_age_s);
    EXPECT_EQ(e.retention.max_bytes, store.max_bytes);
    EXPECT_EQ(e.retention.min_free_bytes, std::int64_t{512} << 20);
    EXPECT_EQ(e.incidents.gap_s, grouping.gap_s);
    EXPECT_EQ(e.incidents.join_window_s, grouping.join_window_s);
    EXPECT_EQ(e.incidents.join_radius_m, grouping.join_radius_m);
  }
  // A configured site's ring is the engine's default (10 fps), and so is the
  // demo's with its rendered cameras: full-size frames.
  for (const SiteConfig& site :
       {SiteConfig(), DemoSiteConfig(DemoCameras::kRendered),
        ParseSiteConfig(R"({"source": {"type": "demo", "cameras": "rendered"}})", "s.json", "")}) {
    EXPECT_EQ(site.evidence.recorder.ring.fps, engine.ring.fps);
    EXPECT_EQ(site.evidence.recorder.min_box_px, engine.min_box_px);
  }
}

TEST(EvidenceConfig, EveryKeyReachesItsOption) {
  const EvidenceSettings e = Demo(R"({
      "ring": {"seconds": 20, "fps": 5, "max_bytes": 1073741824},
      "pre_s": 8, "post_s": 10, "cooldown_s": 120, "clip_max_side": 480, "jpeg_quality": 70,
      "retention": {"max_age_s": 604800, "max_bytes": 5000000000, "min_free_bytes": 0},
      "incidents": {"gap_s": 120, "join_window_s": 10, "join_radius_m": 250}})")
                                 .evidence;
  EXPECT_EQ(e.recorder.ring.seconds, 20);
  EXPECT_EQ(e.recorder.ring.fps, 5);
  EXPECT_EQ(e.recorder.ring.max_bytes, std::size_t{1} << 30);
  EXPECT_EQ(e.recorder.pre_s, 8);
  EXPECT_EQ(e.recorder.post_s, 10);
  EXPECT_EQ(e.recorder.cooldown_s, 120);
  EXPECT_EQ(e.recorder.clip_max_side, 480);
  EXPECT_EQ(e.recorder.jpeg_quality, 70);
  EXPECT_EQ(e.retention.max_age_s, 604800);
  EXPECT_EQ(e.retention.max_bytes, 5000000000);
  EXPECT_EQ(e.retention.min_free_bytes, 0);
  EXPECT_EQ(e.incidents.gap_s, 120);
  EXPECT_EQ(e.incidents.join_window_s, 10);
  EXPECT_EQ(e.incidents.join_radius_m, 250);
}

TEST(EvidenceConfig, BadValuesNameTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"ring": {"secs": 10}})", "site.json: evidence.ring.secs: unknown key"},
      {R"({"clip_width": 640})", "evidence.clip_width: unknown key"},
      {R"({"ring": {"seconds": "12"}})", "evidence.ring.seconds: expected a number"},
      {R"({"ring": {"seconds": 0.5}})", "evidence.ring.seconds: must be in [1"},
      {R"({"ring": {"fps": -1}})", "evidence.ring.fps: must be in [0"},
      {R"({"ring": {"max_bytes": 1000}})", "evidence.ring.max_bytes: must be in [1048576"},
      {R"({"ring": {"max_bytes": 2000000.5}})", "evidence.ring.max_bytes: expected a whole number"},
      {R"({"post_s": 9})",
       "evidence.post_s: pre_s + post_s (14 s) must fit in ring.seconds (12 s)"},
      {R"({"ring": {"seconds": 6}})", "evidence.ring: pre_s + post_s (10 s) must fit"},
      {R"({"clip_max_side": 8})", "evidence.clip_max_side: must be in [16, 8192]"},
      {R"({"jpeg_quality": 85.5})", "evidence.jpeg_quality: expected an integer"},
      {R"({"retention": {"max_age_s": 0}})", "evidence.retention.max_age_s: must be in [60"},
      {R"({"retention": {"max_bytes": -1}})", "evidence.retention.max_bytes: must be in [0"},
      {R"({"retention": {"min_free": 1}})", "evidence.retention.min_free: unknown key"},
      {R"({"retention": []})", "evidence.retention"},
      {R"({"incidents": {"join_radius_m": -5}})", "evidence.incidents.join_radius_m: must be in"},
      {R"({"incidents": {"join_window_s": true}})", "evidence.incidents.join_window_s: expected"},
      {R"({"incidents": {"radius_m": 5}})", "evidence.incidents.radius_m: unknown key"},
  };
  skywatch::testing::ExpectInputErrors([](const std::string& section) { Demo(section); }, cases);
}

}  // namespace
}  // namespace skywatch::server
