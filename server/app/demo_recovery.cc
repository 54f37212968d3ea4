#include "server/app/demo_recovery.h"

#include "engine/guidance/recovery_sim.h"

namespace skywatch::server {
namespace {

constexpr double kWorldYHeadingRad = 0.2;  // the demo site's north (any)

guidance::SimulatedVehicleOptions DemoVehicle() {
  guidance::SimulatedVehicleOptions o;
  o.loiter_centre = DemoPad() + Eigen::Vector3d(3.0, 2.0, 5.0);
  o.loiter_radius_m = 1.5;
  o.loiter_speed_mps = 0.8;
  o.start_yaw_rad = -M_PI / 2 + 0.6;  // guidance aligns it to -pi/2 first
  o.wind_mps = Eigen::Vector3d(1.2, -0.8, 0);
  o.compass_bias_rad = 2.0 * M_PI / 180;
  o.world_y_heading_rad = kWorldYHeadingRad;
  o.seed = 11;
  return o;
}

}  // namespace

Eigen::Vector3d DemoPad() { return Eigen::Vector3d(8.5, 8.0, 0.0); }

sim::Scenario WithRecoveryDrone(sim::Scenario scenario) {
  sim::UavSpec drone;
  drone.id = kRecoveryDroneId;
  drone.wheelbase_m = 0.45;
  drone.path.type = sim::PathType::kHover;  // for the rendered images; the truth is the vehicle's
  drone.path.position = DemoVehicle().loiter_centre;
  scenario.uavs.push_back(drone);
  return scenario;
}

DemoRecovery::DemoRecovery(events::EventBus& bus, const Rig& rig, double edge_margin_rad)
    : vehicle_(DemoVehicle()) {
  guidance::RecoveryControllerOptions o;
  o.pad = DemoPad();
  o.world_y_heading_rad = kWorldYHeadingRad;
  o.guidance.descent_speed_mps = 0.4;  // the seed's 0.1 would make a slow demo
  o.guidance.land_height_m = guidance::BlindZoneHeight(rig, o.pad, edge_margin_rad) + 0.1;
  o.guidance.blind_descent_speed_mps = DemoVehicle().vehicle.land_speed_mps;
  controller_ = std::make_unique<guidance::RecoveryController>(bus, vehicle_, o);
}

PositionAt DemoRecovery::Flight() {
  return [this](TimeNs t) { return vehicle_.Advance(t); };
}

}  // namespace skywatch::server
