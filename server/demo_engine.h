#pragma once
// The built-in demo site of `skywatch serve` (no --config): the simulator's
// `demo` preset drives the real localisation and tracking stages, which
// publish to the EventBus (see demo_engine.cc for what is simulated).
#include <memory>
#include <string>

#include "engine/events/events.h"

namespace skywatch::server {

// A running engine; destroying it stops it (drains its stages).
class RunningEngine {
 public:
  virtual ~RunningEngine() = default;
};

// Starts the demo engine on its own thread (real time, the preset's rate).
std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus);
// The demo site's rig (rig.json text), stored as the active layout when the
// store has none.
std::string DemoRigJson();

}  // namespace skywatch::server
