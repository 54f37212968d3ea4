#pragma once
// Runs the zone rules on the engine's event bus: every TrackUpdate published
// on the bus goes through a ZoneAlerter and the alerts it raises are published
// on the same bus as events::Alert (on the publisher's thread, right after
// the update's other handlers; the rules take microseconds per track and zone).
// Zones can be replaced at any time from any thread (e.g. when an operator
// edits them through the API).
#include <mutex>
#include <vector>

#include "engine/alerts/zone_alerter.h"
#include "engine/events/events.h"

namespace skywatch::alerts {

class AlertMonitor {
 public:
  AlertMonitor(events::EventBus& bus, AlertRules rules, std::vector<Zone> zones);
  AlertMonitor(const AlertMonitor&) = delete;
  AlertMonitor& operator=(const AlertMonitor&) = delete;

  void SetZones(std::vector<Zone> zones);  // throws std::invalid_argument, keeping the old ones
  std::vector<Zone> Zones();
  std::int64_t alerts_raised();

 private:
  void OnEvent(const events::Event& event);

  events::EventBus& bus_;
  std::mutex mutex_;
  ZoneAlerter alerter_;
  std::int64_t raised_ = 0;
  events::ScopedSubscription subscription_;  // last: unsubscribed first
};

}  // namespace skywatch::alerts
