#pragma once
// Synthetic 3D point streams for testing and benchmarking the tracker:
// ground-truth trajectories of drones, a bird seen briefly, static ghosts,
// and per-frame localised points with a realistic anisotropic covariance
// (larger along the viewing direction, growing with range squared like a
// triangulation), misses, clutter and merged points at close approaches.
// Test support only (library skywatch_tracking_synthetic), not the engine.
#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/types.h"
#include "engine/localization/localized_point.h"

namespace skywatch {

// p(t) = origin + velocity (t - t_ref) + amplitude sin(2 pi (t - t_ref) / period) axis:
// straight flight with a smooth weave, exactly at `origin` at t_ref.
struct SyntheticTrajectory {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double t_ref_s = 0.0;
  Eigen::Vector3d weave_axis = Eigen::Vector3d::UnitZ();
  double weave_amplitude_m = 0.0;
  double weave_period_s = 8.0;
  Eigen::Vector3d PositionAt(double t_s) const;
};

enum class SyntheticKind {
  kDrone,  // in the ground truth
  kBird,   // a false target, not in the ground truth
  kGhost,  // a static false point (e.g. a lamp post), not in the ground truth
};

struct SyntheticTarget {
  std::int64_t id = 0;
  SyntheticKind kind = SyntheticKind::kDrone;
  SyntheticTrajectory trajectory;
  double start_s = 0.0, end_s = 1e9;                 // exists (and is ground truth) in [start, end]
  std::vector<std::pair<double, double>> blackouts;  // [from, to): never detected
};

struct SyntheticStreamOptions {
  double fps = 30.0;
  double duration_s = 20.0;
  double miss_probability = 0.1;
  double clutter_per_frame = 1.0;  // Poisson mean, uniform in the box
  Eigen::Vector3d clutter_min{-120.0, -20.0, 2.0};
  Eigen::Vector3d clutter_max{120.0, 160.0, 60.0};
  double near_clutter_per_frame = 0.1;  // Poisson mean, near a random drone
  double near_clutter_radius_m = 6.0;
  Eigen::Vector3d observer = Eigen::Vector3d(0.0, 0.0, 2.0);  // the array
  // sigma_range = range_sigma_per_m2 * range^2 (triangulation),
  // sigma_lateral = angular_sigma_rad * range; range sigma >= lateral.
  double range_sigma_per_m2 = 4e-5;
  double angular_sigma_rad = 1e-3;
  // Two drones closer than this give one point (at their midpoint).
  double merge_distance_m = 0.0;
  std::uint64_t seed = 1;
};

struct TruthSample {
  std::int64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct SyntheticFrame {
  FrameIndex frame = 0;
  TimeNs time = 0;
  std::vector<LocalizedPoint> points;
  // Per point: source target id, -1 for clutter, -2 for a merged point.
  std::vector<std::int64_t> point_source;
  std::vector<TruthSample> truth;  // drones existing in this frame
};

// Point covariance the generator uses (and reports) at `position`.
Eigen::Matrix3d SyntheticPointCovariance(const SyntheticStreamOptions& options,
                                         const Eigen::Vector3d& position);

std::vector<SyntheticFrame> GenerateStream(const std::vector<SyntheticTarget>& targets,
                                           const SyntheticStreamOptions& options);

// Two drones (ids 1, 2) crossing at `angle_deg` at mid-duration, 70 m from
// the observer, `separation_m` apart vertically at the closest approach;
// heading and weave drawn from `seed`.
std::vector<SyntheticTarget> CrossingScenario(double angle_deg, double duration_s, double speed_mps,
                                              double separation_m, std::uint64_t seed);

// `num_drones` drones (ids 1..n) whose paths all cross one point at pairwise
// angles in [30, 150] degrees, passing it `stagger_s` apart.
std::vector<SyntheticTarget> SwarmScenario(int num_drones, double duration_s, double speed_mps,
                                           double stagger_s, std::uint64_t seed);

// A bird (id 900) flying plausibly for `seen_s` around `t_s`, and a static
// ghost (id 901) present all along; appended to `targets`.
void AddBirdAndGhost(double t_s, double seen_s, std::uint64_t seed,
                     std::vector<SyntheticTarget>* targets);

}  // namespace skywatch
