#pragma once
// The hook where `skywatch serve` (no --config) starts the built-in demo site:
// simulator -> localisation -> tracking, publishing to the EventBus. The
// real-time pipeline is issue 8; until the integrator wires it here this is a
// placeholder that publishes NOTHING (no fake tracks, no fake health): it logs
// "demo engine not built yet" once and returns no engine.
#include <memory>

#include "engine/events/events.h"

namespace skywatch::server {

// A running engine; destroying it stops it (drains its stages).
class RunningEngine {
 public:
  virtual ~RunningEngine() = default;
};

// Returns nullptr while the demo engine does not exist.
std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus);

}  // namespace skywatch::server
