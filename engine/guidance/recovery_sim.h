#pragma once
// Closed-loop recovery trials (`skywatch recover --sim`): the UAV simulator
// flies, its position is observed only through the real localisation and
// tracking path (the UAV projected into every camera of the rig with pixel
// noise, misses and latency, then Localizer and Tracker), and Guidance
// commands it. Nothing in the loop reads the simulator's true position
// except the camera projection and the final landing-error measurement.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/guidance/guidance.h"
#include "engine/guidance/uav_sim.h"

namespace skywatch::guidance {

struct RecoveryTrialOptions {
  double camera_rate_hz = 25.0;
  double pixel_sigma_px = 0.5;
  double miss_probability = 0.05;
  double latency_s = 0.06;  // capture -> track available
  double max_wind_mps = 3.0;
  double max_compass_error_deg = 5.0;
  double min_start_height_m = 2.0, max_start_height_m = 6.0;
  double max_start_distance_m = 8.0;
  double pad_diameter_m = 1.0;
  double max_trial_s = 90.0;
  // Optional scripted events (seconds from the operator's start; < 0: never).
  double abort_at_s = -1.0;
  double blind_from_s = -1.0;  // cameras stop seeing the UAV from then on
  GuidanceOptions guidance;
  UavSimOptions vehicle;
};

struct RecoveryTrialResult {
  bool landed = false;            // touched down
  bool on_pad = false;            // touched down within the pad
  double landing_error_m = -1.0;  // horizontal distance to the pad centre at touchdown
  double max_speed_mps = 0.0;     // largest true ground speed during guidance
  double max_command_speed_mps = 0.0;
  Phase final_phase = Phase::kIdle;
  std::string final_reason;
  double duration_s = 0.0;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  double wind_mps = 0.0, compass_error_deg = 0.0;
  bool descended_without_track = false;       // must never happen
  double hover_speed_after_abort_mps = -1.0;  // ground speed 2 s after an abort
};

// Called for every guidance command (e.g. to send it as MAVLink).
using CommandSink = std::function<void(TimeNs now, const GuidanceCommand&)>;

// The default recovery site: four ~160-degree fisheyes around a pad at the
// origin (world z up).
Rig DefaultRecoveryRig();
// Lowest height above `pad` at which at least two cameras still see it, the
// start of the blind zone; with edge_margin_rad, at least that far inside
// their field of view (a detector needs the target and the ring around it
// inside the image circle, docs/recovery.md "Land trigger").
double BlindZoneHeight(const Rig& rig, const Eigen::Vector3d& pad, double edge_margin_rad = 0.0);

RecoveryTrialResult RunRecoveryTrial(const Rig& rig, const RecoveryTrialOptions& options,
                                     std::uint64_t seed, const CommandSink& sink = nullptr);

}  // namespace skywatch::guidance
