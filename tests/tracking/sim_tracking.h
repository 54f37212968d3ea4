#pragma once
// Tracking acceptance harness on the simulator's observation mode: the
// scenario's 2D candidates (sim::GenerateObservations) -> Localizer ->
// Tracker, scored against the simulator's truth with tests/metrics (the
// drones are the truth, the birds are "don't care").
#include <cstdint>

#include "engine/localization/localizer.h"
#include "engine/sim/scenario.h"
#include "engine/tracking/tracker.h"
#include "tests/metrics/mot_metrics.h"

namespace skywatch::testing {

struct SimTrackingOptions {
  LocalizerOptions localizer;
  TrackerOptions tracker;
  // Track-aided association: the confirmed tracks predicted to each frame
  // are handed to the localiser (Localizer::Localize's predictions).
  bool track_aided = true;
  double threshold_m = 1.0;  // metrics match distance
};

struct SimTrackingResult {
  metrics::ClearMotResult mot;
  metrics::IdentityResult identity;
  std::int64_t bird_reports = 0;  // reported track positions on a bird (don't care)
  std::int64_t points = 0;        // localised points, all frames
  // Points farther than threshold_m from every drone and bird: wrong
  // associations (ghost triangulations) or clutter coincidences.
  std::int64_t false_points = 0;
  // Points within threshold_m of a drone.
  std::int64_t drone_points = 0;
  double point_rmse_m = 0.0;      // of the drone points to their drone
  double min_separation_m = 0.0;  // closest approach of two drones (truth)
};

SimTrackingResult RunSimTracking(const sim::Scenario& scenario, std::uint64_t seed,
                                 const SimTrackingOptions& options = {});

// The crossing preset's array, bird, clutter and false target, with
// `num_drones` drones on straight paths that all cross above the array at
// mid-time; drone k heads k * angle_deg (so consecutive paths cross at
// angle_deg), altitude 35 + altitude_step_m * k at the crossing. Misses:
// miss_probability per camera and frame.
sim::Scenario CrossingScenario(int num_drones, double angle_deg, double miss_probability = 0.1,
                               double altitude_step_m = 0.3, double duration_s = 8.0,
                               double speed_mps = 10.0);

// A crowded formation above the crossing preset's array: `num_drones`
// drones side by side, `spacing_m` apart along x (the cam1-cam2 baseline,
// so their epipolar lines nearly coincide in that pair), flying north at
// speed_mps at 35 m; the preset's bird, clutter and false target.
sim::Scenario FormationScenario(int num_drones, double spacing_m, double miss_probability = 0.1,
                                double duration_s = 8.0, double speed_mps = 6.0);

}  // namespace skywatch::testing
