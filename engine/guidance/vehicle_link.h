#pragma once
// Where the recovery controller's commands go (docs/recovery.md, "Console"):
// a real vehicle over MAVLink (MavlinkVehicle) or the simulated cooperative
// UAV of the demo site (SimulatedVehicle). The controller's clock is the
// rig's (the tracks' times); a link reports ages, not times of its own.
#include <Eigen/Core>
#include <string>

#include "engine/core/types.h"
#include "engine/guidance/guidance.h"

namespace skywatch::guidance {

struct VehicleTelemetry {
  double heartbeat_age_s = -1;  // since the vehicle's last heartbeat; < 0: never heard
  bool has_heading = false;
  double compass_heading_rad = 0;  // body x, clockwise from north
  bool landed = false;             // touchdown reported
  // The vehicle's own position estimate (e.g. GPS), world frame: shown to the
  // operator, never used by guidance (which flies on the cameras' track).
  bool has_position = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

class VehicleLink {
 public:
  virtual ~VehicleLink() = default;
  // Called at every guidance step (a hover set-point when aborted).
  virtual void Send(TimeNs now, const GuidanceCommand& command) = 0;
  virtual VehicleTelemetry Telemetry() = 0;
  virtual std::string Name() const = 0;
};

}  // namespace skywatch::guidance
