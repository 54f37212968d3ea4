#pragma once
// The built-in demo site of `skywatch serve` (no --config, or a config whose
// source is "demo"): the simulator's `demo` preset as the site's cameras,
// the whole surveillance pipeline on them, publishing to the EventBus (see
// demo_engine.cc for what is simulated in each DemoCameras mode).
#include <memory>
#include <optional>
#include <string>

#include "engine/events/events.h"
#include "server/app/evidence_config.h"
#include "server/app/site_config.h"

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

struct DemoEngineOptions {
  DemoCameras cameras = DemoCameras::kSimulated;
  // > 1 runs the simulated site that much faster (tests).
  double speed = 1.0;
  // The alerts' recorder (a site config's "evidence" section); none:
  // DefaultEvidenceSettings for the cameras.
  std::optional<evidence::EvidenceOptions> evidence;
  // kRendered: every camera's detector (a site config's "detector" section).
  SiteDetectorSettings detector;
  double images_rate_hz = 2;  // console images per camera and second
};
// The demo engine's options from the site config (source "demo").
DemoEngineOptions DemoOptions(const SiteConfig& site, double speed);

// Starts the demo engine: its pipeline on threads of its own in real time at
// the preset's rate (x speed), its alerts' recorder, the console's images
// and the cooperative drone of the recovery demo.
std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus,
                                               const DemoEngineOptions& options = {});
// The demo site's rig (rig.json text), stored as the active layout when the
// store has none.
std::string DemoRigJson();

}  // namespace skywatch::server
