#pragma once
// The built-in demo site of `skywatch serve` (no --config): the simulator's
// `demo` preset drives the real localisation and tracking stages, which
// publish to the EventBus (see demo_engine.cc for what is simulated).
#include <memory>
#include <string>

#include "engine/events/events.h"
#include "server/app/evidence_config.h"

namespace skywatch::guidance {
class RecoveryController;
}

namespace skywatch::server {

// A running engine; destroying it stops it (drains its stages).
class RunningEngine {
 public:
  virtual ~RunningEngine() = default;
  // The controller of the site's recoverable vehicle; nullptr: none.
  virtual guidance::RecoveryController* recovery() { return nullptr; }
};

// Starts the demo engine on its own thread (real time, the preset's rate;
// `speed` > 1 runs the simulated site that much faster, for tests), its
// alerts' recorder with `evidence` (a site config's "evidence" section).
std::unique_ptr<RunningEngine> StartDemoEngine(
    events::EventBus& bus, double speed = 1.0,
    const evidence::EvidenceOptions& evidence = DefaultEvidenceSettings(true).recorder);
// The demo site's rig (rig.json text), stored as the active layout when the
// store has none.
std::string DemoRigJson();

}  // namespace skywatch::server
