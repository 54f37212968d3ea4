#include "engine/guidance/uav_sim.h"

#include <algorithm>

#include "engine/guidance/frames.h"

namespace skywatch::guidance {

UavSim::UavSim(const UavSimOptions& options, const UavState& initial,
               const Eigen::Vector3d& wind_mps, double compass_bias_rad, std::uint64_t seed)
    : options_(options),
      state_(initial),
      wind_(wind_mps),
      compass_bias_(compass_bias_rad),
      rng_(seed) {}

void UavSim::SetVelocityBody(const Eigen::Vector3d& v_body, double yaw_rate_rps, TimeNs now) {
  command_body_ = v_body;
  command_yaw_rate_ =
      std::clamp(yaw_rate_rps, -options_.max_yaw_rate_rps, options_.max_yaw_rate_rps);
  last_setpoint_ = now;
}

void UavSim::Land() { state_.landing = true; }

double UavSim::CompassHeading(double world_y_heading) const {
  // Inverse of YawFromCompass, plus the bias.
  return WrapAngle(M_PI / 2 - state_.yaw_rad + world_y_heading + compass_bias_);
}

void UavSim::Step(double dt, TimeNs now) {
  if (state_.landed) return;
  Eigen::Vector3d target_world;
  double yaw_rate = 0.0;
  if (state_.landing) {
    target_world = Eigen::Vector3d(0, 0, -options_.land_speed_mps);
  } else if (NsToSeconds(now - last_setpoint_) > options_.setpoint_timeout_s) {
    target_world.setZero();  // set-point timeout: brake and hover
  } else {
    target_world = WorldFromBodyVelocity(command_body_, state_.yaw_rad);
    yaw_rate = command_yaw_rate_;
  }
  // Velocity loop: first-order lag with an acceleration limit.
  Eigen::Vector3d accel = (target_world - state_.velocity) / options_.velocity_time_constant_s;
  if (accel.norm() > options_.max_accel_mps2) accel *= options_.max_accel_mps2 / accel.norm();
  state_.velocity += accel * dt;
  // Wind: the part the loop does not reject.
  std::normal_distribution<double> n01(0.0, 1.0);
  const double wind_speed = wind_.norm();
  const double tau = options_.gust_time_constant_s;
  const double sigma = options_.gust_sigma_fraction * wind_speed;
  const double decay = std::exp(-dt / tau);
  for (int i = 0; i < 2; ++i)
    gust_[i] = gust_[i] * decay + sigma * std::sqrt(1 - decay * decay) * n01(rng_);
  const Eigen::Vector3d drift = options_.wind_drift_fraction * wind_;
  const Eigen::Vector3d ground_velocity =
      state_.velocity + gust_ + Eigen::Vector3d(drift.x(), drift.y(), 0);
  state_.ground_velocity = ground_velocity;
  state_.position += ground_velocity * dt;
  // FRD yaw rate is clockwise; our yaw is counter-clockwise.
  state_.yaw_rad = WrapAngle(state_.yaw_rad - yaw_rate * dt);
  if (state_.position.z() <= 0.0) {
    state_.position.z() = 0.0;
    state_.velocity.setZero();
    state_.landed = true;
  }
}

}  // namespace skywatch::guidance
