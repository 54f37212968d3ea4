#include "engine/guidance/guidance.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>

#include "engine/guidance/frames.h"

namespace skywatch::guidance {

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kIdle:
      return "idle";
    case Phase::kAlign:
      return "align";
    case Phase::kApproach:
      return "approach";
    case Phase::kDescend:
      return "descend";
    case Phase::kLand:
      return "land";
    case Phase::kLanded:
      return "landed";
    case Phase::kHold:
      return "hold";
    case Phase::kAbort:
      return "abort";
  }
  return "unknown";
}

void GuidanceOptions::Check() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0))
      throw std::invalid_argument(std::string("guidance option ") + name + " must be positive");
  };
  positive(cruise_speed_mps, "cruise_speed_mps");
  positive(approach_gain_per_s, "approach_gain_per_s");
  positive(capture_radius_m, "capture_radius_m");
  positive(capture_speed_mps, "capture_speed_mps");
  positive(descent_speed_mps, "descent_speed_mps");
  positive(max_speed_mps, "max_speed_mps");
  positive(max_accel_mps2, "max_accel_mps2");
  positive(max_yaw_rate_rps, "max_yaw_rate_rps");
  positive(max_track_age_s, "max_track_age_s");
  positive(max_position_sigma_m, "max_position_sigma_m");
  positive(hold_timeout_s, "hold_timeout_s");
  positive(link_timeout_s, "link_timeout_s");
  positive(blind_descent_speed_mps, "blind_descent_speed_mps");
  positive(disturbance_time_constant_s, "disturbance_time_constant_s");
  positive(land_tolerance_m, "land_tolerance_m");
  positive(land_settle_timeout_s, "land_settle_timeout_s");
  if (!(land_coast_s >= 0))
    throw std::invalid_argument("guidance option land_coast_s must be >= 0");
  if (!(land_height_m >= 0))
    throw std::invalid_argument("guidance option land_height_m must be >= 0");
  if (cruise_speed_mps > max_speed_mps || descent_speed_mps > max_speed_mps) {
    throw std::invalid_argument(
        "guidance options cruise/descent speed must not exceed max_speed_mps");
  }
  if ((geofence_max - geofence_min).minCoeff() <= 0)
    throw std::invalid_argument("guidance geofence is empty");
}

namespace {

double Seconds(TimeNs dt) { return NsToSeconds(dt); }

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

void Enter(GuidanceState* s, Phase phase, TimeNs now, const std::string& reason) {
  s->phase = phase;
  s->phase_since = now;
  s->reason = reason;
}

}  // namespace

bool TrackUsable(const GuidanceInput& in, const GuidanceOptions& o, std::string* why) {
  if (!in.has_track) {
    *why = "no track";
    return false;
  }
  if (Seconds(in.now - in.track_time) > o.max_track_age_s) {
    *why = "track stale";
    return false;
  }
  const double max_var = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(in.position_covariance)
                             .eigenvalues()
                             .maxCoeff();
  if (!(max_var <= o.max_position_sigma_m * o.max_position_sigma_m)) {
    *why = "track too uncertain";
    return false;
  }
  return true;
}

GuidanceStep Step(const GuidanceState& prev, const GuidanceInput& in, const GuidanceOptions& o) {
  GuidanceStep out{prev, {}};
  GuidanceState& s = out.state;
  GuidanceCommand& cmd = out.command;
  const double dt =
      prev.last_step > 0 ? std::clamp(Seconds(in.now - prev.last_step), 0.0, 1.0) : 0.0;
  s.last_step = in.now;

  // ---- transitions that can happen in any active phase --------------------
  const bool active =
      s.phase != Phase::kIdle && s.phase != Phase::kLanded && s.phase != Phase::kAbort;
  std::string why;
  const bool usable = TrackUsable(in, o, &why);
  if (active) {
    if (in.operator_abort) {
      Enter(&s, Phase::kAbort, in.now, "operator abort");
    } else if (in.last_heartbeat > 0 && Seconds(in.now - in.last_heartbeat) > o.link_timeout_s) {
      Enter(&s, Phase::kAbort, in.now, "link lost");
    } else if (in.landed && s.phase == Phase::kLand) {
      Enter(&s, Phase::kLanded, in.now, "touchdown");
    } else if (s.phase != Phase::kLand && usable &&
               ((in.position - o.geofence_min).minCoeff() < 0 ||
                (o.geofence_max - in.position).minCoeff() < 0)) {
      Enter(&s, Phase::kAbort, in.now, "outside geofence");
    } else if (s.phase != Phase::kLand && s.phase != Phase::kHold && !usable) {
      s.resume_phase = s.phase;
      Enter(&s, Phase::kHold, in.now, why);
    } else if (s.phase == Phase::kHold) {
      if (usable) {
        Enter(&s, s.resume_phase, in.now, "track recovered");
      } else if (Seconds(in.now - s.phase_since) > o.hold_timeout_s) {
        Enter(&s, Phase::kAbort, in.now, "track lost during hold: " + why);
      }
    }
  } else if (s.phase == Phase::kIdle && in.operator_start && !in.operator_abort) {
    if (usable) {
      Enter(&s, Phase::kAlign, in.now, "operator start");
    } else {
      s.reason = "cannot start: " + why;
    }
  }

  // ---- phase actions --------------------------------------------------------
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  double yaw_rate = 0.0;
  const Eigen::Vector2d to_pad = (in.pad - in.position).head<2>();
  const double dist_xy = to_pad.norm();
  switch (s.phase) {
    case Phase::kAlign: {
      const double err = WrapAngle(o.target_yaw_rad - in.yaw_rad);  // counter-clockwise error
      yaw_rate = -std::clamp(o.yaw_gain_per_s * err, -o.max_yaw_rate_rps,
                             o.max_yaw_rate_rps);  // FRD: clockwise +
      if (std::abs(err) < o.align_tolerance_rad) {
        s.approach_height = in.position.z();
        s.approach_start = in.position;
        Enter(&s, Phase::kApproach, in.now, "heading aligned");
        yaw_rate = 0.0;
      }
      break;
    }
    case Phase::kApproach: {
      // Stage 1. The seed's eq. (16) scales V by the fraction of the way
      // still to go; with the remaining distance d this is speed = V * d / D
      // (D = distance at the start). We use the same proportional law with
      // the gain as a parameter, speed = min(V, k d), which does not depend
      // on where the approach started (docs/recovery.md).
      const double speed =
          std::clamp(o.approach_gain_per_s * dist_xy, o.min_approach_speed_mps, o.cruise_speed_mps);
      if (dist_xy > 1e-9)
        v_world.head<2>() = to_pad / dist_xy * std::min(speed, dist_xy / std::max(dt, 0.05));
      v_world.z() = std::clamp(o.height_gain_per_s * (s.approach_height - in.position.z()),
                               -o.cruise_speed_mps, o.cruise_speed_mps);
      if (dist_xy < o.capture_radius_m && in.velocity.head<2>().norm() < o.capture_speed_mps) {
        Enter(&s, Phase::kDescend, in.now, "above the pad");
      }
      break;
    }
    case Phase::kDescend: {
      // Stage 2. Disturbance: what the vehicle does beyond our (lagged)
      // command; its slow part is the drift the blind descent will suffer.
      const Eigen::Vector2d error_velocity =
          in.velocity.head<2>() - prev.last_command_world.head<2>();
      if (usable && dt > 0)
        s.disturbance +=
            (error_velocity - s.disturbance) * std::min(1.0, dt / o.disturbance_time_constant_s);
      const double blind_s = o.land_height_m / o.blind_descent_speed_mps;
      const Eigen::Vector2d aim = in.pad.head<2>() - s.disturbance * blind_s;
      Eigen::Vector2d v_xy = (aim - in.position.head<2>()) * o.hold_gain_per_s - s.disturbance;
      if (v_xy.norm() > o.cruise_speed_mps) v_xy *= o.cruise_speed_mps / v_xy.norm();
      v_world.head<2>() = v_xy;
      // Touchdown if the land command went out now: today's velocity error
      // coasts on briefly, the drift lasts the whole blind descent.
      const Eigen::Vector2d touchdown = in.position.head<2>() +
                                        (in.velocity.head<2>() - s.disturbance) * o.land_coast_s +
                                        s.disturbance * blind_s;
      cmd.touchdown_valid = true;
      cmd.predicted_touchdown = Eigen::Vector3d(touchdown.x(), touchdown.y(), in.pad.z());
      // Slow down into the land height rather than overshoot it into the
      // blind zone (the vehicle lags); then hold that height.
      const double above = in.position.z() - in.pad.z() - o.land_height_m;
      if (above <= o.land_tolerance_m && !s.settling) {
        s.settling = true;
        s.settle_since = in.now;
      }
      v_world.z() = s.settling ? std::clamp(-o.height_gain_per_s * above, -o.descent_speed_mps,
                                            o.descent_speed_mps)
                               : -std::min(o.descent_speed_mps, o.height_gain_per_s * above);
      if (s.settling && usable) {
        const bool on_target = (touchdown - in.pad.head<2>()).norm() <= o.land_tolerance_m;
        if (on_target || Seconds(in.now - s.settle_since) >= o.land_settle_timeout_s) {
          Enter(&s, Phase::kLand, in.now,
                on_target ? "blind-zone boundary reached, touchdown predicted on the pad"
                          : "blind-zone boundary reached, settle timeout");
          v_world.setZero();
        }
      }
      break;
    }
    default:
      break;  // idle, hold, abort, land, landed: zero velocity (hover)
  }

  // Rate limit (acceleration) and speed limit, in the world frame.
  if (dt > 0) {
    const Eigen::Vector3d dv = ClampNorm(v_world - prev.last_command_world, o.max_accel_mps2 * dt);
    v_world = prev.last_command_world + dv;
  }
  if (s.phase == Phase::kHold || s.phase == Phase::kAbort || s.phase == Phase::kIdle) {
    v_world.setZero();  // hover now: a failsafe is not rate limited
  }
  v_world = ClampNorm(v_world, o.max_speed_mps);
  s.last_command_world = v_world;

  cmd.phase = s.phase;
  cmd.velocity_world = v_world;
  cmd.velocity_body = BodyFromWorldVelocity(v_world, in.yaw_rad);
  cmd.yaw_rate_rps = yaw_rate;
  cmd.land = s.phase == Phase::kLand;
  cmd.send_setpoint =
      s.phase != Phase::kLand && s.phase != Phase::kLanded && s.phase != Phase::kIdle;
  cmd.pad_valid = usable && (s.phase == Phase::kAlign || s.phase == Phase::kApproach ||
                             s.phase == Phase::kDescend || s.phase == Phase::kLand);
  if (cmd.pad_valid)  // a rotation, the same for a displacement as for a velocity
    cmd.pad_body = BodyFromWorldVelocity(in.pad - in.position, in.yaw_rad);
  return out;
}

}  // namespace skywatch::guidance
