#include "engine/guidance/sim_vehicle.h"

#include <cmath>

#include "engine/guidance/frames.h"

namespace skywatch::guidance {

SimulatedVehicle::SimulatedVehicle(SimulatedVehicleOptions options) : options_(std::move(options)) {
  Launch();
}

void SimulatedVehicle::Launch() {
  UavState initial;
  initial.position = options_.loiter_centre + Eigen::Vector3d(options_.loiter_radius_m, 0, 0);
  initial.yaw_rad = options_.start_yaw_rad;
  uav_ = std::make_unique<UavSim>(options_.vehicle, initial, options_.wind_mps,
                                  options_.compass_bias_rad,
                                  options_.seed + static_cast<std::uint64_t>(launches_++));
  guided_ = false;
  landed_at_ = -1;
}

void SimulatedVehicle::FlyLoiter() {
  // Counter-clockwise round the circle, pulled back onto it and its height.
  const UavState& s = uav_->state();
  const Eigen::Vector3d r = s.position - options_.loiter_centre;
  const Eigen::Vector2d radial =
      r.head<2>().norm() > 1e-6 ? Eigen::Vector2d(r.head<2>().normalized()) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d tangent(-radial.y(), radial.x());
  const double k = options_.loiter_gain_per_s;
  const Eigen::Vector2d v_xy = options_.loiter_speed_mps * tangent -
                               k * (r.head<2>().norm() - options_.loiter_radius_m) * radial;
  const Eigen::Vector3d v_world(v_xy.x(), v_xy.y(), -k * r.z());
  uav_->SetVelocityBody(BodyFromWorldVelocity(v_world, s.yaw_rad), 0.0, now_);
}

Eigen::Vector3d SimulatedVehicle::Advance(TimeNs now) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!started_) {
    now_ = now;
    started_ = true;
  }
  const TimeNs step = SecondsToNs(options_.step_s);
  while (now_ + step <= now) {
    if (uav_->state().landed) {
      if (landed_at_ < 0) landed_at_ = now_;
      if (NsToSeconds(now_ - landed_at_) >= options_.relaunch_after_s) Launch();
    } else if (guided_ && NsToSeconds(now_ - last_setpoint_) >= options_.resume_after_s) {
      guided_ = false;
    }
    if (!guided_ && !uav_->state().landed) FlyLoiter();
    now_ += step;
    uav_->Step(options_.step_s, now_);
  }
  return uav_->state().position;
}

UavState SimulatedVehicle::State() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return uav_->state();
}

bool SimulatedVehicle::Guided() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return guided_;
}

void SimulatedVehicle::Send(TimeNs /*now*/, const GuidanceCommand& command) {
  // The vehicle acts on a command when it arrives: at its own current time.
  std::lock_guard<std::mutex> lock(mutex_);
  if (uav_->state().landed) return;
  if (command.land) {
    uav_->Land();
    guided_ = true;
    last_setpoint_ = now_;
  } else if (command.send_setpoint) {
    uav_->SetVelocityBody(command.velocity_body, command.yaw_rate_rps, now_);
    guided_ = true;
    last_setpoint_ = now_;
  }
}

VehicleTelemetry SimulatedVehicle::Telemetry() {
  std::lock_guard<std::mutex> lock(mutex_);
  VehicleTelemetry t;
  t.heartbeat_age_s = 0;
  t.has_heading = true;
  t.compass_heading_rad = uav_->CompassHeading(options_.world_y_heading_rad);
  t.landed = uav_->state().landed;
  t.has_position = true;  // a perfect GPS: the truth (the console shows it)
  t.position = uav_->state().position;
  return t;
}

}  // namespace skywatch::guidance
