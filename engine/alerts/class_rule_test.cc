// Alert rules by class (class_rule.h, docs/alerts.md "Classes"): zones alert
// on drones and unknown tracks, never on birds, as configured per zone.
#include "engine/alerts/class_rule.h"

#include <gtest/gtest.h>

#include <string>

#include "engine/alerts/zone_alerter.h"

namespace skywatch::alerts {
namespace {

Zone Disc(ClassRule rule = {}) {
  Zone z{"pad", CylinderShape{{0, 0}, 10}, 0, 60};
  z.class_rule = rule;
  return z;
}

events::TrackState Track(TrackId id, double t, TargetClass c, double score) {
  events::TrackState s;
  s.id = id;
  s.t = t;
  s.position = {-20 + 5 * t, 0, 30};  // inside for 2 s <= t <= 6 s
  s.velocity = {5, 0, 0};
  s.state = "confirmed";
  s.target_class = c;
  s.class_score = score;
  return s;
}

// Ten seconds at 10 Hz of the tracks `make(t)` gives; the alerts raised.
std::vector<events::Alert> RunTenSeconds(
    ZoneAlerter& alerter, const std::function<std::vector<events::TrackState>(double)>& make) {
  std::vector<events::Alert> out;
  for (int f = 0; f < 100; ++f) {
    events::TrackUpdate u;
    u.frame = f;
    u.t = f * 0.1;
    u.tracks = make(u.t);
    for (auto& a : alerter.Update(u)) out.push_back(a);
  }
  return out;
}

TEST(ClassRule, DefaultAlertsOnDronesAndUnknownNeverOnBirdsOrAircraft) {
  const ClassRule rule;
  EXPECT_TRUE(rule.Alerts(TargetClass::kDrone, 0.6));
  EXPECT_TRUE(rule.Alerts(TargetClass::kUnknown, 1.0));  // no class evidence at all
  EXPECT_TRUE(rule.Alerts(TargetClass::kUnknown, 0.5));
  EXPECT_FALSE(rule.Alerts(TargetClass::kUnknown, 0.49));
  EXPECT_FALSE(rule.Alerts(TargetClass::kBird, 0.99));
  EXPECT_FALSE(rule.Alerts(TargetClass::kAircraft, 0.99));
}

TEST(ClassRule, ABirdInAZoneRaisesNothingADroneDoes) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 3;
  ZoneAlerter alerter(rules, {Disc()});
  const auto alerts = RunTenSeconds(alerter, [](double t) {
    return std::vector<events::TrackState>{Track(7, t, TargetClass::kBird, 0.9),
                                           Track(8, t, TargetClass::kDrone, 0.8)};
  });
  ASSERT_EQ(alerts.size(), 2u);  // the drone's entry and loiter, nothing of the bird
  for (const auto& a : alerts) EXPECT_EQ(a.track_id, 8);
  EXPECT_EQ(alerts[0].kind, "zone_entry");
  EXPECT_DOUBLE_EQ(alerts[0].t, 2.0);
  EXPECT_EQ(alerts[0].message, "track 8 (drone 0.80) entered zone pad");
  EXPECT_EQ(alerts[1].kind, "loiter");
}

TEST(ClassRule, UnknownAlertsAboveTheZonesScore) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 0;
  ClassRule strict;
  strict.unknown_min_score = 0.9;
  ZoneAlerter alerter(rules, {Disc(strict)});
  const auto alerts = RunTenSeconds(alerter, [](double t) {
    return std::vector<events::TrackState>{Track(1, t, TargetClass::kUnknown, 0.6),
                                           Track(2, t, TargetClass::kUnknown, 0.95),
                                           Track(3, t, TargetClass::kUnknown, 1.0)};
  });
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_EQ(alerts[0].track_id, 2);
  EXPECT_EQ(alerts[1].track_id, 3);
  EXPECT_EQ(alerts[1].message, "track 3 entered zone pad");  // unknown: as before classes
}

TEST(ClassRule, AZoneCanAlertOnBirds) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 0;
  ZoneAlerter alerter(rules, {Disc(ClassRule{{TargetClass::kBird}, 0.5})});
  const auto alerts = RunTenSeconds(alerter, [](double t) {
    return std::vector<events::TrackState>{Track(7, t, TargetClass::kBird, 0.9),
                                           Track(8, t, TargetClass::kDrone, 0.8)};
  });
  ASSERT_EQ(alerts.size(), 1u);
  EXPECT_EQ(alerts[0].track_id, 7);
}

TEST(ClassRule, ADroneCalledABirdForAMomentIsOneStayForLongerANewOne) {
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 0;
  rules.rearm_s = 1;
  // Inside from t = 2 to 6 s; a bird for 0.5 s at 3 s, then for 1.5 s at 4 s.
  ZoneAlerter alerter(rules, {Disc()});
  const auto alerts = RunTenSeconds(alerter, [](double t) {
    const bool bird = (t >= 3.0 && t < 3.5) || (t >= 4.0 && t < 5.5);
    return std::vector<events::TrackState>{
        Track(8, t, bird ? TargetClass::kBird : TargetClass::kDrone, 0.8)};
  });
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_DOUBLE_EQ(alerts[0].t, 2.0);
  EXPECT_NEAR(alerts[1].t, 5.5, 1e-9);
}

TEST(ClassRule, CheckNamesTheZoneAndTheField) {
  Zone z = Disc(ClassRule{{}, 0.5});
  try {
    z.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "zone 'pad': classes must name at least one class");
  }
  z = Disc(ClassRule{{TargetClass::kDrone, TargetClass::kDrone}, 0.5});
  EXPECT_THROW(z.Check(), std::invalid_argument);
  z = Disc(ClassRule{{TargetClass::kDrone}, 1.5});
  EXPECT_THROW(z.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch::alerts
