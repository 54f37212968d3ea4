#pragma once
// A quadrotor-like vehicle for closed-loop recovery tests (docs/recovery.md):
// it follows body-frame velocity set-points with a first-order lag and an
// acceleration limit, as an autopilot's velocity loop does; wind leaves a
// residual steady drift and gusts (an Ornstein-Uhlenbeck velocity error); its
// compass has a fixed bias; after a land command it descends at its own land
// speed, holding (imperfectly) its horizontal position.
#include <Eigen/Core>
#include <random>

#include "engine/core/types.h"

namespace skywatch::guidance {

struct UavSimOptions {
  double velocity_time_constant_s = 0.35;
  double max_accel_mps2 = 3.0;
  double max_yaw_rate_rps = 1.0;
  double land_speed_mps = 0.5;  // ArduPilot LAND_SPEED default (PX4: 0.7)
  // Share of the wind speed left as steady drift / gust velocity sigma once
  // the vehicle's velocity loop has rejected what it can.
  double wind_drift_fraction = 0.01;
  double gust_sigma_fraction = 0.02;
  double gust_time_constant_s = 1.0;
  // No set-point for this long while flying guided: the vehicle brakes and
  // hovers (PX4's offboard loss / ArduPilot's guided timeout).
  double setpoint_timeout_s = 0.5;
};

struct UavState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();         // world, z up
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();         // the velocity loop's
  Eigen::Vector3d ground_velocity = Eigen::Vector3d::Zero();  // with wind effects
  double yaw_rad = 0.0;  // true yaw, counter-clockwise from world +x
  bool landing = false;
  bool landed = false;
};

class UavSim {
 public:
  UavSim(const UavSimOptions& options, const UavState& initial, const Eigen::Vector3d& wind_mps,
         double compass_bias_rad, std::uint64_t seed);

  // A velocity set-point in the body FRD frame and a yaw rate (FRD:
  // clockwise positive), at time `now`.
  void SetVelocityBody(const Eigen::Vector3d& v_body, double yaw_rate_rps, TimeNs now);
  void Land();
  void Step(double dt_s, TimeNs now);

  const UavState& state() const { return state_; }
  // Compass heading of the body x axis, clockwise from north, given the
  // heading of the world +y axis (what the vehicle would report).
  double CompassHeading(double world_y_heading) const;

 private:
  UavSimOptions options_;
  UavState state_;
  Eigen::Vector3d wind_;
  double compass_bias_;
  std::mt19937_64 rng_;
  Eigen::Vector3d command_body_ = Eigen::Vector3d::Zero();
  double command_yaw_rate_ = 0.0;
  TimeNs last_setpoint_ = 0;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
};

}  // namespace skywatch::guidance
