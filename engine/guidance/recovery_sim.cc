#include "engine/guidance/recovery_sim.h"

#include <cmath>
#include <deque>
#include <optional>
#include <random>

#include "engine/guidance/frames.h"
#include "engine/localization/localizer.h"
#include "engine/tracking/frame_fusion.h"
#include "engine/tracking/tracker.h"

namespace skywatch::guidance {
namespace {

struct PendingFrame {
  FrameIndex frame;
  TimeNs time;
  FrameCandidates candidates;
};

// Cameras that see p at least edge_margin_rad inside their field of view.
int CamerasSeeing(const Rig& rig, const Eigen::Vector3d& p, double edge_margin_rad = 0.0) {
  int n = 0;
  for (const auto& rc : rig.cameras) {
    const Eigen::Vector3d in_cam = rc.world_from_cam->Inverse() * p;
    n += rc.camera.Sees(in_cam) &&
                 Camera::FieldAngle(in_cam) <= rc.camera.MaxFieldAngle() - edge_margin_rad
             ? 1
             : 0;
  }
  return n;
}

}  // namespace

Rig DefaultRecoveryRig() {
  Rig rig;
  const double s = 4.0;
  const Eigen::Vector3d centres[] = {{s, s, 0}, {-s, s, 0}, {-s, -s, 0}, {s, -s, 0}};
  for (int i = 0; i < 4; ++i) {
    RigCamera rc;
    rc.id = "cam" + std::to_string(i + 1);
    rc.camera = Camera(CameraModelId::kKannalaBrandt, 1024, 1024,
                       {330.0, 330.0, 511.5, 511.5, 0.01, -0.002, 0.0, 0.0, 0.0}, 160.0);
    Rigid3d pose;  // optical axis straight up; camera x = world x, y = world y
    pose.translation = centres[i];
    rc.world_from_cam = pose;
    rig.cameras.push_back(rc);
  }
  return rig;
}

double BlindZoneHeight(const Rig& rig, const Eigen::Vector3d& pad, double edge_margin_rad) {
  for (double h = 0.0; h < 50.0; h += 0.01) {
    if (CamerasSeeing(rig, pad + Eigen::Vector3d(0, 0, h), edge_margin_rad) >= 2) return h;
  }
  return 50.0;
}

RecoveryTrialResult RunRecoveryTrial(const Rig& rig, const RecoveryTrialOptions& o,
                                     std::uint64_t seed, const CommandSink& sink) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d pad = Eigen::Vector3d::Zero();
  const double world_y_heading = 2 * M_PI * u01(rng);  // the site's north, any

  RecoveryTrialResult result;
  // Start inside the array's view: seen by at least three cameras.
  Eigen::Vector3d start;
  do {
    const double r = o.max_start_distance_m * std::sqrt(u01(rng));
    const double a = 2 * M_PI * u01(rng);
    start = Eigen::Vector3d(
        r * std::cos(a), r * std::sin(a),
        o.min_start_height_m + (o.max_start_height_m - o.min_start_height_m) * u01(rng));
  } while (CamerasSeeing(rig, start) < 3);
  const double wind_dir = 2 * M_PI * u01(rng);
  result.wind_mps = o.max_wind_mps * u01(rng);
  result.compass_error_deg = o.max_compass_error_deg * (2 * u01(rng) - 1);
  result.start = start;

  UavState initial;
  initial.position = start;
  initial.yaw_rad = 2 * M_PI * u01(rng) - M_PI;
  UavSim uav(o.vehicle, initial,
             result.wind_mps * Eigen::Vector3d(std::cos(wind_dir), std::sin(wind_dir), 0),
             result.compass_error_deg * M_PI / 180, rng());

  GuidanceOptions gopt = o.guidance;
  gopt.land_height_m = BlindZoneHeight(rig, pad) + 0.1;
  gopt.blind_descent_speed_mps = o.vehicle.land_speed_mps;  // the vehicle's configured land speed
  gopt.Check();

  FusionOptions fopt;
  fopt.localizer.pixel_sigma_px = o.pixel_sigma_px;
  fopt.localizer.miss_probability = o.miss_probability;
  fopt.tracker.classes[0].max_speed_mps = 10.0;
  // The recovered UAV is cooperative and hovers while waiting for the
  // operator: static-ghost suppression would never confirm it.
  fopt.tracker.suppress_static = false;
  FrameFusion fusion(rig, fopt);
  const Tracker& tracker = fusion.tracker();

  const double dt = 1.0 / o.camera_rate_hz;
  const TimeNs step_ns = SecondsToNs(dt);
  const TimeNs start_ns = SecondsToNs(1.0);  // operator presses start after 1 s of hover
  std::deque<PendingFrame> pending;
  std::optional<TrackId> selected;
  std::optional<TrackState> selected_state;
  GuidanceState gstate;
  std::optional<TimeNs> abort_time;
  TimeNs now = 0;
  FrameIndex frame = 0;

  for (; NsToSeconds(now) < o.max_trial_s; now += step_ns, ++frame) {
    // 1. The cameras see the UAV (true position -> noisy pixels).
    FrameCandidates cands;
    cands.frame = frame;
    cands.time = now;
    cands.pixels.resize(rig.cameras.size());
    const bool blind = o.blind_from_s >= 0 && NsToSeconds(now - start_ns) >= o.blind_from_s;
    for (std::size_t c = 0; c < rig.cameras.size() && !blind; ++c) {
      const auto& rc = rig.cameras[c];
      Eigen::Vector2d px;
      if (!rc.camera.Sees(rc.world_from_cam->Inverse() * uav.state().position, &px)) continue;
      if (u01(rng) < o.miss_probability) continue;
      cands.pixels[c].push_back(px + o.pixel_sigma_px * Eigen::Vector2d(n01(rng), n01(rng)));
    }
    pending.push_back({frame, now, std::move(cands)});
    // 2. Localisation and tracking of what has arrived (latency).
    while (!pending.empty() && pending.front().time + SecondsToNs(o.latency_s) <= now) {
      const PendingFrame& f = pending.front();
      const auto tracks = fusion.Process(f.candidates).tracks;
      selected_state.reset();
      for (const auto& t : tracks) {
        if (!selected && t.status == TrackStatus::kConfirmed)
          selected = t.id;  // the operator's pick
        if (selected && t.id == *selected) selected_state = t;
      }
      pending.pop_front();
    }
    // 3. Guidance.
    GuidanceInput in;
    in.now = now;
    in.pad = pad;
    in.yaw_rad = YawFromCompass(uav.CompassHeading(world_y_heading), world_y_heading);
    in.last_heartbeat = now;
    in.landed = uav.state().landed;
    in.operator_start = now >= start_ns;
    in.operator_abort = o.abort_at_s >= 0 && NsToSeconds(now - start_ns) >= o.abort_at_s;
    if (selected_state) {
      for (const auto& p : tracker.Predict(now)) {
        if (p.id != *selected) continue;
        in.has_track = true;
        in.track_time = selected_state->last_update_time;
        in.position = p.position;
        in.velocity = p.velocity;
        in.position_covariance = p.position_covariance;
      }
    }
    const GuidanceStep step = Step(gstate, in, gopt);
    gstate = step.state;
    const GuidanceCommand& cmd = step.command;
    if (sink) sink(now, cmd);
    const bool fresh = in.has_track && NsToSeconds(now - in.track_time) <= gopt.max_track_age_s;
    if (cmd.velocity_world.z() < -1e-3 && !fresh) result.descended_without_track = true;
    if (cmd.land) {
      uav.Land();
    } else if (cmd.send_setpoint) {
      uav.SetVelocityBody(cmd.velocity_body, cmd.yaw_rate_rps, now);
    } else if (now < start_ns) {
      uav.SetVelocityBody(Eigen::Vector3d::Zero(), 0.0, now);  // hovering before start
    }
    result.max_command_speed_mps =
        std::max(result.max_command_speed_mps, cmd.velocity_world.norm());
    // 4. The vehicle flies.
    for (int k = 0; k < 4; ++k) uav.Step(dt / 4, now + k * step_ns / 4);
    if (now >= start_ns)
      result.max_speed_mps = std::max(result.max_speed_mps, uav.state().ground_velocity.norm());
    if (gstate.phase == Phase::kAbort && !abort_time) abort_time = now;
    if (abort_time && NsToSeconds(now - *abort_time) >= 2.0) {
      result.hover_speed_after_abort_mps = uav.state().ground_velocity.norm();
      break;
    }
    // After touchdown guidance sees it once more (next step) and ends in kLanded.
    if (uav.state().landed && gstate.phase == Phase::kLanded) break;
  }
  result.duration_s = NsToSeconds(now);
  result.final_phase = gstate.phase;
  result.final_reason = gstate.reason;
  result.landed = uav.state().landed;
  if (result.landed) {
    result.landing_error_m = (uav.state().position - pad).head<2>().norm();
    result.on_pad = result.landing_error_m <= o.pad_diameter_m / 2;
  }
  return result;
}

}  // namespace skywatch::guidance
