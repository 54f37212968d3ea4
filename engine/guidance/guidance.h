#pragma once
// Recovery ("recycling") guidance: a pure function from (guidance state,
// track of the UAV, pad, UAV heading, operator input, time) to the next state
// and a velocity command. The seed's two stages (docs/recovery.md):
//
//   align    yaw the UAV to a fixed world heading (compass + the site's north)
//   approach stage 1: proportional velocity control to above the pad at the
//            height the approach started at
//   descend  stage 2: constant-speed descent above the pad, horizontal
//            position held by a small proportional term
//   land     at the boundary of the cameras' blind zone, the land command
//
// Failsafes: a track that is stale or too uncertain -> hold (hover); if it
// does not recover within hold_timeout_s -> abort (hover, no further
// guidance). Operator abort, link loss and leaving the geofence -> abort.
// Nothing here ever commands a descent without a fresh, certain track.
#include <Eigen/Core>
#include <string>

#include "engine/core/types.h"

namespace skywatch::guidance {

enum class Phase { kIdle, kAlign, kApproach, kDescend, kLand, kLanded, kHold, kAbort };
const char* PhaseName(Phase phase);

struct GuidanceOptions {
  double cruise_speed_mps = 1.0;     // V of the seed's eq. (16)
  double approach_gain_per_s = 0.8;  // speed = gain * distance, capped at V
  double min_approach_speed_mps = 0.05;
  double capture_radius_m = 0.06;   // stage 1 -> 2 when this close ...
  double capture_speed_mps = 0.08;  // ... and this slow (horizontal)
  double descent_speed_mps = 0.25;  // stage 2 (the seed: about 0.1)
  double hold_gain_per_s = 0.8;     // horizontal position hold in stage 2
  double height_gain_per_s = 1.0;   // altitude hold in stage 1
  double max_speed_mps = 1.5;       // never exceeded (3D norm)
  double max_accel_mps2 = 1.5;      // command rate limit
  double max_yaw_rate_rps = 0.6;
  double yaw_gain_per_s = 1.5;
  double align_tolerance_rad = 0.05;
  double target_yaw_rad = -M_PI / 2;  // the seed: body x along world -y
  double land_height_m = 1.0;         // blind-zone boundary above the pad
  // The blind final descent (docs/recovery.md, "Land trigger"). Below
  // land_height_m the vehicle lands on its own at its configured land speed
  // (ArduPilot LAND_SPEED, PX4 MPC_LAND_SPEED) and nothing corrects it, so
  // guidance (1) estimates the disturbance velocity the vehicle's own loop
  // leaves (track velocity minus command, low-pass) and feeds it forward,
  // (2) holds an aim point upwind of the pad by that drift times the blind
  // descent time, and (3) at land_height_m stops and sends the land command
  // only once the touchdown it predicts is within land_tolerance_m of the
  // pad (or after land_settle_timeout_s).
  double blind_descent_speed_mps = 0.5;
  double disturbance_time_constant_s = 2.0;
  double land_coast_s = 0.7;  // how long today's velocity error persists after the land command
  double land_tolerance_m = 0.03;
  double land_settle_timeout_s = 4.0;
  double max_track_age_s = 0.3;        // older -> hold
  double max_position_sigma_m = 0.25;  // sqrt(largest eigenvalue) above -> hold
  double hold_timeout_s = 2.0;         // hold this long -> abort
  double link_timeout_s = 3.0;         // no vehicle heartbeat -> abort
  Eigen::Vector3d geofence_min = Eigen::Vector3d(-50, -50, -1);
  Eigen::Vector3d geofence_max = Eigen::Vector3d(50, 50, 30);
  void Check() const;  // throws std::invalid_argument naming the field
};

// What guidance knows of the UAV each step.
struct GuidanceInput {
  TimeNs now = 0;
  bool has_track = false;
  TimeNs track_time = 0;  // time of the track's last measurement update
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, z up
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Identity();
  double yaw_rad = 0.0;                           // from YawFromCompass
  Eigen::Vector3d pad = Eigen::Vector3d::Zero();  // landing point, world
  bool operator_start = false;                    // arm + start (from kIdle)
  bool operator_abort = false;
  TimeNs last_heartbeat = 0;  // from the vehicle
  bool landed = false;        // vehicle reports touchdown
};

struct GuidanceState {
  Phase phase = Phase::kIdle;
  Phase resume_phase = Phase::kIdle;  // phase a hold returns to
  TimeNs phase_since = 0;
  TimeNs last_step = 0;
  double approach_height = 0.0;                              // z kept during stage 1
  Eigen::Vector3d approach_start = Eigen::Vector3d::Zero();  // the seed's I_uav
  Eigen::Vector3d last_command_world = Eigen::Vector3d::Zero();
  Eigen::Vector2d disturbance = Eigen::Vector2d::Zero();  // estimated, world, stage 2
  bool settling = false;  // at the land height, waiting for a good touchdown prediction
  TimeNs settle_since = 0;
  std::string reason;  // why the last transition happened
};

struct GuidanceCommand {
  Phase phase = Phase::kIdle;
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();  // z up
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();   // FRD
  double yaw_rate_rps = 0.0;  // positive: clockwise seen from above (FRD)
  bool land = false;          // send MAV_CMD_NAV_LAND
  bool send_setpoint = true;  // false once landing/landed/aborted-and-stopped
  // The pad relative to the UAV in the body FRD frame (for LANDING_TARGET),
  // valid while guiding on a usable track.
  bool pad_valid = false;
  Eigen::Vector3d pad_body = Eigen::Vector3d::Zero();
  // Where guidance expects the vehicle to touch down if it landed now
  // (world), valid in stage 2.
  bool touchdown_valid = false;
  Eigen::Vector3d predicted_touchdown = Eigen::Vector3d::Zero();
};

struct GuidanceStep {
  GuidanceState state;
  GuidanceCommand command;
};

// Whether guidance may act on the track of `input` (present, fresh, certain);
// otherwise `why` says what is wrong ("no track", "track stale", ...).
bool TrackUsable(const GuidanceInput& input, const GuidanceOptions& options, std::string* why);

// The pure guidance law.
GuidanceStep Step(const GuidanceState& state, const GuidanceInput& input,
                  const GuidanceOptions& options);

}  // namespace skywatch::guidance
