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

// The demo scenario's landing pad (world, metres): amid the four cameras.
Eigen::Vector3d DemoPad();
// `scenario` with the cooperative drone added (id "recovery1"; its truth is
// then supplied by DemoRecovery).
sim::Scenario WithRecoveryDrone(sim::Scenario scenario);

class DemoRecovery {
 public:
  // `cameras` runs a scenario WithRecoveryDrone.
  DemoRecovery(events::EventBus& bus, SimulatedObservations& cameras);
  guidance::RecoveryController& controller() { return *controller_; }
  guidance::SimulatedVehicle& vehicle() { return vehicle_; }

 private:
  guidance::SimulatedVehicle vehicle_;
  std::unique_ptr<guidance::RecoveryController> controller_;
};

}  // namespace skywatch::server
