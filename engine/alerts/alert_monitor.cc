#include "engine/alerts/alert_monitor.h"

namespace skywatch::alerts {

AlertMonitor::AlertMonitor(events::EventBus& bus, AlertRules rules, std::vector<Zone> zones)
    : bus_(bus),
      alerter_(rules, std::move(zones)),
      subscription_(bus, [this](const events::Event& event) { OnEvent(event); }) {}

void AlertMonitor::SetZones(std::vector<Zone> zones) {
  std::lock_guard<std::mutex> lock(mutex_);
  alerter_.SetZones(std::move(zones));
}

std::vector<Zone> AlertMonitor::Zones() {
  std::lock_guard<std::mutex> lock(mutex_);
  return alerter_.zones();
}

std::int64_t AlertMonitor::alerts_raised() {
  std::lock_guard<std::mutex> lock(mutex_);
  return raised_;
}

void AlertMonitor::OnEvent(const events::Event& event) {
  const auto* update = std::get_if<events::TrackUpdate>(&event);
  if (update == nullptr) return;
  std::vector<events::Alert> alerts;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    alerts = alerter_.Update(*update);
    raised_ += static_cast<std::int64_t>(alerts.size());
  }
  // Outside the lock: handlers of the alert may call back (e.g. Zones()).
  for (const auto& alert : alerts) bus_.Publish(alert);
}

}  // namespace skywatch::alerts
