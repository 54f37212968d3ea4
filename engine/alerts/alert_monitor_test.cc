#include "engine/alerts/alert_monitor.h"

#include <gtest/gtest.h>

#include <vector>

namespace skywatch::alerts {
namespace {

TEST(AlertMonitor, TrackUpdatesOnTheBusBecomeAlertsOnTheBus) {
  events::EventBus bus;
  std::vector<events::Alert> alerts;
  events::ScopedSubscription sink(bus, [&](const events::Event& e) {
    if (const auto* a = std::get_if<events::Alert>(&e)) alerts.push_back(*a);
  });
  AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 1;
  AlertMonitor monitor(bus, rules, {Zone{"pad", CylinderShape{{0, 0}, 5}, 0, 30}});
  for (int f = 0; f < 20; ++f) {  // 10 Hz, 5 m/s east: inside from frame 5 (x = -5)
    events::TrackUpdate u;
    u.frame = f;
    u.t = f * 0.1;
    events::TrackState s;
    s.id = 2;
    s.t = u.t;
    s.position = {-7.5 + 0.5 * f, 0, 10};  // x = -5 at frame 5
    s.velocity = {5, 0, 0};
    u.tracks.push_back(s);
    bus.Publish(u);
  }
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_EQ(alerts[0].kind, "zone_entry");
  EXPECT_NEAR(alerts[0].t, 0.5, 1e-9);
  EXPECT_EQ(alerts[1].kind, "loiter");
  EXPECT_NEAR(alerts[1].t, 1.5, 1e-9);
  EXPECT_EQ(monitor.alerts_raised(), 2);

  // A bad zone list is refused and the old one stays.
  EXPECT_THROW(monitor.SetZones({Zone{"bad", CylinderShape{{0, 0}, -1}, 0, 30}}),
               std::invalid_argument);
  ASSERT_EQ(monitor.Zones().size(), 1u);
  EXPECT_EQ(monitor.Zones()[0].id, "pad");
  monitor.SetZones({});
  EXPECT_TRUE(monitor.Zones().empty());
}

}  // namespace
}  // namespace skywatch::alerts
