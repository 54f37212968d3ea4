#include "engine/alerts/zone_alerter.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace skywatch::alerts {
namespace {

constexpr double kDt = 0.1;  // 10 Hz frame sets

Zone Disc() { return Zone{"tower", CylinderShape{{0, 0}, 10}, 20, 60}; }

events::TrackState At(TrackId id, double t, Point3 p, Point3 v) {
  events::TrackState s;
  s.id = id;
  s.t = t;
  s.position = p;
  s.velocity = v;
  s.state = "confirmed";
  return s;
}

struct Fired {
  int frame;
  events::Alert alert;
};

// Runs `frames` frame sets; `track(frame, t)` gives the one track of each.
std::vector<Fired> RunFrames(ZoneAlerter& alerter, int frames,
                             const std::function<events::TrackState(int, double)>& track,
                             int first_frame = 0) {
  std::vector<Fired> fired;
  for (int f = first_frame; f < first_frame + frames; ++f) {
    events::TrackUpdate u;
    u.frame = f;
    u.t = f * kDt;
    u.tracks.push_back(track(f, u.t));
    for (auto& a : alerter.Update(u)) fired.push_back({f, a});
  }
  return fired;
}

// x = -30 + 5 t along y = 0 at 40 m: inside the disc (|x| <= 10) for
// 4 s <= t <= 8 s, i.e. frames 40..80.
events::TrackState Crossing(int, double t) { return At(7, t, {-30 + 5 * t, 0, 40}, {5, 0, 0}); }

TEST(ZoneAlerter, CrossingACylinderRaisesEachRuleOnceAtItsFrame) {
  AlertRules rules;
  rules.predict_horizon_s = 2.55;
  rules.loiter_s = 3;
  ZoneAlerter alerter(rules, {Disc()});
  const auto fired = RunFrames(alerter, 200, Crossing);
  ASSERT_EQ(fired.size(), 3u);
  // Predicted: the first frame at most 2.55 s before the entry at 4 s is
  // frame 15 (t = 1.5, 2.5 s ahead; frame 14 is 2.6 s ahead).
  EXPECT_EQ(fired[0].frame, 15);
  EXPECT_EQ(fired[0].alert.kind, "predicted_entry");
  EXPECT_EQ(fired[0].alert.message, "track 7 will enter zone tower in 2.5 s");
  EXPECT_EQ(fired[1].frame, 40);  // x = -10 at t = 4 s
  EXPECT_EQ(fired[1].alert.kind, "zone_entry");
  EXPECT_NEAR(fired[1].alert.t, 4.0, 1e-9);
  EXPECT_EQ(fired[2].frame, 70);  // inside for 3 s
  EXPECT_EQ(fired[2].alert.kind, "loiter");
  EXPECT_EQ(fired[2].alert.message, "track 7 has been in zone tower for 3.0 s");
  for (const auto& f : fired) {
    EXPECT_EQ(f.alert.track_id, 7);
    EXPECT_EQ(f.alert.zone, "tower");
  }
  EXPECT_EQ(fired[0].alert.id, 1);
  EXPECT_EQ(fired[1].alert.id, 2);
  EXPECT_EQ(fired[2].alert.id, 3);
}

TEST(ZoneAlerter, PredictionLeadTimeIsTheHorizon) {
  AlertRules rules;
  rules.predict_horizon_s = 10;
  rules.loiter_s = 0;  // off
  ZoneAlerter alerter(rules, {Disc()});
  const auto fired = RunFrames(alerter, 200, Crossing);
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[0].frame, 0);  // 4 s ahead, within 10 s from the start
  EXPECT_EQ(fired[0].alert.message, "track 7 will enter zone tower in 4.0 s");
  EXPECT_EQ(fired[1].frame, 40);
}

TEST(ZoneAlerter, ShortStayDoesNotLoiterAndRulesCanBeOff) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 4.5;  // the crossing stays 4 s
  ZoneAlerter alerter(rules, {Disc()});
  const auto fired = RunFrames(alerter, 200, Crossing);
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].alert.kind, "zone_entry");
}

TEST(ZoneAlerter, JitterOnTheBoundaryIsOneStay) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 3;
  ZoneAlerter alerter(rules, {Disc()});
  // In and out of the wall every frame (x = -10 +- 0.5) for 5 s.
  const auto fired = RunFrames(alerter, 50, [](int f, double t) {
    return At(3, t, {f % 2 == 0 ? -9.5 : -10.5, 0, 40}, {0.1, 0, 0});
  });
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[0].frame, 0);
  EXPECT_EQ(fired[0].alert.kind, "zone_entry");
  EXPECT_EQ(fired[1].frame, 30);  // the stay started at frame 0
  EXPECT_EQ(fired[1].alert.kind, "loiter");
}

TEST(ZoneAlerter, ALongExitRearmsEntry) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.rearm_s = 3;
  ZoneAlerter alerter(rules, {Disc()});
  // Inside for frames 0..9, outside for 4 s (frames 10..49), inside again.
  const auto fired = RunFrames(alerter, 60, [](int f, double t) {
    const bool in = f < 10 || f >= 50;
    return At(3, t, {in ? 0.0 : 30.0, 0, 40}, {0, 0, 0});
  });
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[0].frame, 0);
  EXPECT_EQ(fired[1].frame, 50);
}

TEST(ZoneAlerter, SlowTracksAreNotExtrapolated) {
  AlertRules rules;
  rules.min_speed_mps = 0.5;
  ZoneAlerter alerter(rules, {Disc()});
  // 0.4 m/s towards the wall 1 m away: would enter in 2.5 s.
  const auto fired = RunFrames(alerter, 10, [](int, double t) {
    return At(1, t, {-11 + 0.4 * t, 0, 40}, {0.4, 0, 0});
  });
  EXPECT_TRUE(fired.empty());
}

TEST(ZoneAlerter, ATrackThatVanishesStartsAfresh) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  ZoneAlerter alerter(rules, {Disc()});
  auto inside = [](int, double t) { return At(5, t, {0, 0, 40}, {0, 0, 0}); };
  EXPECT_EQ(RunFrames(alerter, 5, inside).size(), 1u);
  EXPECT_TRUE(alerter.Update(events::TrackUpdate{}).empty());  // track 5 gone
  EXPECT_EQ(RunFrames(alerter, 5, inside, 6).size(), 1u);      // a new track 5
}

TEST(ZoneAlerter, SetZonesKeepsStateOfUnchangedZonesOnly) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  ZoneAlerter alerter(rules, {Disc()});
  auto inside = [](int, double t) { return At(5, t, {0, 0, 40}, {0, 0, 0}); };
  EXPECT_EQ(RunFrames(alerter, 5, inside).size(), 1u);
  alerter.SetZones({Disc()});  // same geometry: the stay goes on
  EXPECT_TRUE(RunFrames(alerter, 5, inside, 5).empty());
  Zone wider = Disc();
  std::get<CylinderShape>(wider.shape).radius = 12;
  alerter.SetZones({wider});  // changed: a new entry
  EXPECT_EQ(RunFrames(alerter, 5, inside, 10).size(), 1u);
  EXPECT_THROW(alerter.SetZones({Disc(), Disc()}), std::invalid_argument);  // duplicate id
  EXPECT_EQ(std::get<CylinderShape>(alerter.zones()[0].shape).radius, 12);  // unchanged
}

TEST(ZoneAlerter, TwoTracksTwoZonesInTrackThenZoneOrder) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  Zone second{"runway", PrismShape{{{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}}, 0, 100};
  ZoneAlerter alerter(rules, {Disc(), second});
  events::TrackUpdate u;
  u.t = 1;
  u.tracks = {At(9, 1, {0, 0, 40}, {}), At(4, 1, {40, 40, 40}, {})};
  const auto fired = alerter.Update(u);
  ASSERT_EQ(fired.size(), 3u);
  EXPECT_EQ(fired[0].track_id, 9);
  EXPECT_EQ(fired[0].zone, "tower");
  EXPECT_EQ(fired[1].track_id, 9);
  EXPECT_EQ(fired[1].zone, "runway");
  EXPECT_EQ(fired[2].track_id, 4);
  EXPECT_EQ(fired[2].zone, "runway");
}

TEST(AlertRules, CheckNamesTheField) {
  AlertRules rules;
  rules.loiter_s = -1;
  try {
    rules.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loiter_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace skywatch::alerts
