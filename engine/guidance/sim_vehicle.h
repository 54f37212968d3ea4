#pragma once
// A simulated cooperative UAV behind the VehicleLink interface (the demo
// site's recoverable drone, docs/recovery.md "Console"): the UavSim vehicle
// model, flying its own loiter circle until guidance streams set-points,
// then following them (PX4 offboard / ArduPilot guided); it brakes to a hover
// when they stop, goes back to its loiter after `resume_after_s` without
// any, and relaunches onto the loiter circle `relaunch_after_s` after a
// touchdown. Time is the rig's clock: Advance() is called with each camera
// frame's time and returns the true position the cameras see.
#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <string>

#include "engine/guidance/uav_sim.h"
#include "engine/guidance/vehicle_link.h"

namespace skywatch::guidance {

struct SimulatedVehicleOptions {
  UavSimOptions vehicle;
  Eigen::Vector3d loiter_centre = Eigen::Vector3d(0, 0, 5);  // world, the circle's height
  double loiter_radius_m = 2.0;
  double loiter_speed_mps = 0.8;
  double loiter_gain_per_s = 0.5;  // pull back onto the circle
  double start_yaw_rad = 0.0;      // counter-clockwise from world +x
  Eigen::Vector3d wind_mps = Eigen::Vector3d::Zero();
  double compass_bias_rad = 0.0;
  double world_y_heading_rad = 0.0;  // the site's north, for the compass
  double resume_after_s = 30.0;
  double relaunch_after_s = 20.0;
  double step_s = 0.01;  // simulation step
  std::uint64_t seed = 1;
};

class SimulatedVehicle : public VehicleLink {
 public:
  explicit SimulatedVehicle(SimulatedVehicleOptions options);

  // Flies to time `now` (non-decreasing; earlier is ignored); the true position.
  Eigen::Vector3d Advance(TimeNs now);
  UavState State() const;
  // Whether it follows guidance's set-points (false: its own loiter).
  bool Guided() const;

  void Send(TimeNs now, const GuidanceCommand& command) override;
  VehicleTelemetry Telemetry() override;
  std::string Name() const override { return "simulated"; }

 private:
  void Launch();
  void FlyLoiter();

  SimulatedVehicleOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<UavSim> uav_;
  TimeNs now_ = 0;
  bool started_ = false;
  bool guided_ = false;
  TimeNs last_setpoint_ = 0;
  TimeNs landed_at_ = -1;
  int launches_ = 0;
};

}  // namespace skywatch::guidance
