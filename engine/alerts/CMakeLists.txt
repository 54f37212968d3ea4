# Protected zones and the alert rules on live tracks (docs/alerts.md): zone
# geometry (prism, cylinder), entry / predicted entry / loiter rules, and the
# monitor that turns TrackUpdate events into Alert events on the bus.
skywatch_library(alerts
  SOURCES class_rule.cc zone.cc zone_alerter.cc alert_monitor.cc
  DEPS skywatch::events skywatch::core)

skywatch_test(alerts_test
  SOURCES zone_test.cc zone_alerter_test.cc alert_monitor_test.cc class_rule_test.cc
  DEPS skywatch::alerts)
