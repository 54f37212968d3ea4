#include "engine/c2/c2_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <stdexcept>

#include "engine/c2/sapient_v2.pb.h"
#include "engine/core/error.h"

namespace skywatch::c2 {
namespace {

const GeodeticPoint kSite{51.1789, -1.8262, 230.5};
const UtcNs kNoon = *ParseUtcIso8601("2026-01-01T12:00:00Z");

C2Options Options() {
  C2Options o;
  o.sapient.node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  o.sapient.session_start = kNoon;
  o.asterix.sac = 25;
  o.asterix.sic = 100;
  return o;
}

C2Track Track(TrackId id, Eigen::Vector3d p, Eigen::Vector3d v) {
  C2Track t;
  t.id = id;
  t.position = p;
  t.velocity = v;
  return t;
}

std::string Hex(const std::string& bytes) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char c : bytes) {
    if (!s.empty()) s += ' ';
    s += d[c >> 4];
    s += d[c & 15];
  }
  return s;
}

// ../shared/reference/c2/asterix: the hand-made record tshark dissected
// (SAC 25, SIC 100, 12:00:00.5, 51.1789 -1.8262, 4.5 / -2.25 m/s, track 42,
// 230.5 m, 0.5 m/s climb). Our second record of the track is that record.
TEST(C2Encoder, AsterixRecordIsTheReferenceRecord) {
  C2Encoder e(C2Format::kAsterix, Options(), kSite, kNoon);
  const C2Frame f0{0, 0.0, {Track(42, {0, 0, 0}, {4.5, -2.25, 0.5})}};
  const C2Frame f1{1, 0.5, {Track(42, {0, 0, 0}, {4.5, -2.25, 0.5})}};
  const auto first = e.Encode(f0);
  ASSERT_EQ(first.size(), 1u);
  // The first record of a track: I062/080 extended with TSB.
  EXPECT_EQ(Hex(first[0]),
            "3e 00 20 bb 0d 14 19 64 01 54 60 00 00 91 93 56 ff fa ce 34 00 12 ff f7 00 2a ad 20 "
            "00 79 00 10");
  const auto second = e.Encode(f1);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(Hex(second[0]),
            "3e 00 1f bb 0d 14 19 64 01 54 60 40 00 91 93 56 ff fa ce 34 00 12 ff f7 00 2a ac 00 "
            "79 00 10");
  // One block per frame set, one record per track; a frame without tracks sends nothing.
  const C2Frame three{2,
                      1.0,
                      {Track(42, {0, 0, 0}, {0, 0, 0}), Track(7, {10, 0, 0}, {0, 0, 0}),
                       Track(70000, {0, 10, 0}, {0, 0, 0})}};
  const auto block = e.Encode(three);
  ASSERT_EQ(block.size(), 1u);
  EXPECT_EQ(block[0].size(), 3u + 28 + 29 + 29);
  EXPECT_TRUE(e.Encode(C2Frame{3, 1.5, {}}).empty());
}

TEST(C2Encoder, AsterixClampsToTheItemRanges) {
  C2Encoder e(C2Format::kAsterix, Options(), kSite, kNoon);
  const auto b = e.Encode(C2Frame{0, 0, {Track(1, {0, 0, 0}, {1e5, -1e5, 1e4})}});
  // VX, VY at +-2^15 LSB, rate of climb at the top of its 16 bits.
  EXPECT_EQ(Hex(b[0].substr(20, 4)), "7f ff 80 00");
  EXPECT_EQ(Hex(b[0].substr(30, 2)), "7f ff");
}

TEST(C2Encoder, CotEventCarriesPositionTimesAndType) {
  C2Options o = Options();
  o.cot.affiliation = 'h';
  o.cot.stale_s = 10;
  C2Encoder e(C2Format::kCot, o, kSite, kNoon);
  C2Track t = Track(42, {0, 0, 0}, {0, -5, 0});
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c.diagonal() << 4, 1, 9;
  t.covariance = c;
  t.target_class = TargetClass::kDrone;
  t.class_score = 0.75;
  const auto events = e.Encode(C2Frame{0, 1.25, {t}});
  ASSERT_EQ(events.size(), 1u);
  const std::string& x = events[0];
  EXPECT_EQ(x.find('\n'), std::string::npos);
  EXPECT_NE(x.find("uid=\"skywatch-track-42\" type=\"a-h-A-M-H-Q\" how=\"m-f\" "
                   "time=\"2026-01-01T12:00:01.250Z\" start=\"2026-01-01T12:00:01.250Z\" "
                   "stale=\"2026-01-01T12:00:11.250Z\""),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<point lat=\"51.178900000\" lon=\"-1.826200000\" hae=\"230.500\" ce=\"2.00\" "
                   "le=\"3.00\"/>"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<track course=\"180.00\" speed=\"5.000\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("class drone p=0.75"), std::string::npos) << x;
  EXPECT_EQ(e.ForFile(x), x + "\n");
  // No class: an air track; no covariance: errors unknown.
  const auto plain = e.Encode(C2Frame{0, 0, {Track(3, {1, 2, 3}, {0, 0, 0})}});
  EXPECT_NE(plain[0].find("type=\"a-h-A\""), std::string::npos);
  EXPECT_NE(plain[0].find("ce=\"9999999.00\" le=\"9999999.00\""), std::string::npos);
}

TEST(C2Encoder, SapientDetectionReportParsesBack) {
  C2Encoder e(C2Format::kSapient, Options(), kSite, kNoon);
  C2Track t = Track(42, {100, 200, 50}, {4.5, -2.25, 0.5});
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c.diagonal() << 4, 1, 9;
  t.covariance = c;
  t.target_class = TargetClass::kDrone;
  t.class_score = 0.75;
  const auto a = e.Encode(C2Frame{10, 2.0, {t}});
  const auto b = e.Encode(C2Frame{11, 2.1, {t}});
  ASSERT_EQ(a.size(), 1u);
  const std::uint32_t n = static_cast<unsigned char>(a[0][0]) |
                          static_cast<unsigned char>(a[0][1]) << 8 |
                          static_cast<unsigned char>(a[0][2]) << 16 |
                          static_cast<std::uint32_t>(static_cast<unsigned char>(a[0][3])) << 24;
  ASSERT_EQ(n + 4, a[0].size());
  sapient_msg::bsi_flex_335_v2_0::SapientMessage m, m2;
  ASSERT_TRUE(m.ParseFromString(a[0].substr(4)));
  ASSERT_TRUE(m2.ParseFromString(b[0].substr(4)));
  EXPECT_EQ(m.timestamp().seconds(), kNoon / 1000000000 + 2);
  EXPECT_EQ(m.timestamp().nanos(), 0);
  EXPECT_EQ(m.node_id(), "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01");
  const auto& r = m.detection_report();
  const std::regex ulid("[0-7][0-9A-HJKMNP-TV-Z]{25}");
  EXPECT_TRUE(std::regex_match(r.report_id(), ulid));
  EXPECT_TRUE(std::regex_match(r.object_id(), ulid));
  EXPECT_EQ(r.object_id(), m2.detection_report().object_id());  // stable per track
  EXPECT_NE(r.report_id(), m2.detection_report().report_id());  // new per report
  // The reference's CartConvert vector for (100, 200, 50) at 51.1789 -1.8262 100, +130.5 m up.
  const geo::SiteFrame site(kSite);
  const GeodeticPoint g = site.ToGeodetic({100, 200, 50});
  EXPECT_DOUBLE_EQ(r.location().x(), g.lon_deg);
  EXPECT_DOUBLE_EQ(r.location().y(), g.lat_deg);
  EXPECT_DOUBLE_EQ(r.location().z(), g.alt_m);
  const geo::MetresPerDegree mpd = geo::MetresPerDegreeAt(g);
  EXPECT_NEAR(r.location().x_error() * mpd.lon, 2.0, 1e-3);
  EXPECT_NEAR(r.location().y_error() * mpd.lat, 1.0, 1e-3);
  EXPECT_NEAR(r.location().z_error(), 3.0, 1e-3);
  EXPECT_EQ(r.location().coordinate_system(),
            sapient_msg::bsi_flex_335_v2_0::LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M);
  EXPECT_EQ(r.location().datum(), sapient_msg::bsi_flex_335_v2_0::LOCATION_DATUM_WGS84_E);
  ASSERT_EQ(r.classification_size(), 1);
  EXPECT_EQ(r.classification(0).type(), "Air Vehicle");
  EXPECT_FLOAT_EQ(r.classification(0).confidence(), 0.75f);
  EXPECT_EQ(r.classification(0).sub_class(0).type(), "UAV Rotary Wing");
  EXPECT_EQ(r.classification(0).sub_class(0).level(), 1);
  EXPECT_NEAR(r.enu_velocity().east_rate(), 4.5, 1e-3);
  EXPECT_NEAR(r.enu_velocity().north_rate(), -2.25, 1e-3);
}

TEST(C2Encoder, OptionsAreChecked) {
  C2Options o = Options();
  o.cot.affiliation = 'x';
  EXPECT_THROW(C2Encoder(C2Format::kCot, o, kSite, kNoon), std::invalid_argument);
  o = Options();
  o.sapient.node_id = "node-1";
  EXPECT_THROW(C2Encoder(C2Format::kSapient, o, kSite, kNoon), std::invalid_argument);
  o = Options();
  o.asterix.sic = 256;
  EXPECT_THROW(C2Encoder(C2Format::kAsterix, o, kSite, kNoon), std::invalid_argument);
  EXPECT_EQ(ParseC2Format("sapient"), C2Format::kSapient);
  EXPECT_FALSE(ParseC2Format("mqtt").has_value());
}

TEST(C2Encoder, TrackRowsBecomeFrameSets) {
  std::vector<TrackRow> rows(4);
  rows[0].frame = 5;
  rows[0].track_id = 1;
  rows[1].frame = 4;
  rows[1].track_id = 2;
  rows[2].frame = 5;
  rows[2].track_id = 3;
  rows[3].frame = 4;
  rows[3].track_id = 4;
  rows[3].x = 7;
  rows[3].target_class = TargetClass::kBird;
  rows[3].class_score = 0.625;
  const auto frames = FramesFromTrackRows(rows);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].frame, 4);
  ASSERT_EQ(frames[0].tracks.size(), 2u);
  EXPECT_EQ(frames[0].tracks[1].id, 4);
  EXPECT_EQ(frames[0].tracks[1].position.x(), 7);
  EXPECT_EQ(frames[0].tracks[1].target_class, TargetClass::kBird);
  EXPECT_EQ(frames[0].tracks[1].class_score, 0.625);
  EXPECT_EQ(frames[0].tracks[0].target_class, TargetClass::kUnknown);  // the row's default
  EXPECT_EQ(frames[0].tracks[0].class_score, 1.0);
  EXPECT_EQ(frames[1].tracks[0].id, 1);
  EXPECT_EQ(frames[1].tracks[1].id, 3);
}

// Rows no camera array produces (found by fuzz_export: t = 1e12 s wrapped
// the CoT time into 1734, a coordinate of 1e300 m printed as an empty
// attribute): refused, naming frame and track.
TEST(C2Encoder, TrackRowsBeyondWhatAnArraySeesAreInputErrors) {
  const auto refused = [](TrackRow row) -> std::string {
    try {
      (void)FramesFromTrackRows({row});
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  TrackRow ok;
  ok.frame = 3;
  ok.track_id = 7;
  ok.t = 1e8;
  ok.x = 9e5;
  ok.vx = 9e3;
  EXPECT_EQ(refused(ok), "");
  TrackRow late = ok;
  late.t = 1e12;
  EXPECT_NE(refused(late).find("frame 3, track 7: t = "), std::string::npos) << refused(late);
  TrackRow far = ok;
  far.y = 1e300;
  EXPECT_NE(refused(far).find("1000 km"), std::string::npos) << refused(far);
  TrackRow fast = ok;
  fast.vz = -2e4;
  EXPECT_NE(refused(fast).find("10 km/s"), std::string::npos) << refused(fast);
  TrackRow nan = ok;
  nan.z = std::nan("");
  EXPECT_NE(refused(nan), "");
}

}  // namespace
}  // namespace skywatch::c2
