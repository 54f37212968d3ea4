#pragma once
// The demo site's recoverable drone (docs/recovery.md "Console"): one
// cooperative UAV added to the demo scenario, flown by the vehicle simulator
// (engine/guidance/sim_vehicle.h) and seen by the demo's simulated cameras,
// so the demo pipeline localises and tracks it like any drone; the recovery
// controller acts on that track and commands the simulated vehicle. It
// loiters 5 m above and ~3.6 m from the pad, in the array's view.
#include <memory>

#include "engine/events/events.h"
#include "engine/guidance/recovery_controller.h"
#include "engine/guidance/sim_vehicle.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/sim/scenario.h"

namespace skywatch::server {

// The cooperative drone's id in the demo scenario.
inline constexpr const char* kRecoveryDroneId = "recovery1";
// The demo scenario's landing pad (world, metres): amid the four cameras.
Eigen::Vector3d DemoPad();
// `scenario` with the cooperative drone added (kRecoveryDroneId; its truth
// is then supplied by DemoRecovery::Flight).
sim::Scenario WithRecoveryDrone(sim::Scenario scenario);

// A detector on rendered frames loses a target whose blob and contrast ring
// reach the image circle's edge: the rendered demo's drone went stale at the
// edge's land height (docs/recovery.md "Land trigger").
inline constexpr double kRenderedEdgeMarginRad = 3.0 * 3.14159265358979323846 / 180.0;

class DemoRecovery {
 public:
  // `rig`: the demo's (the guidance lands in its blind zone, where fewer than
  // two cameras see the drone at least `edge_margin_rad` inside their field
  // of view: 0 for simulated observations, which reach the very edge;
  // kRenderedEdgeMarginRad for a detector on frames).
  DemoRecovery(events::EventBus& bus, const Rig& rig, double edge_margin_rad);
  // Where the vehicle is at each frame time: the cameras' external UAV
  // kRecoveryDroneId (SimulatedVideo / SimulatedObservations::SetExternalUav),
  // which advances the vehicle's simulation.
  PositionAt Flight();
  guidance::RecoveryController& controller() { return *controller_; }
  guidance::SimulatedVehicle& vehicle() { return vehicle_; }

 private:
  guidance::SimulatedVehicle vehicle_;
  std::unique_ptr<guidance::RecoveryController> controller_;
};

}  // namespace skywatch::server
