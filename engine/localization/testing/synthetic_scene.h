#pragma once
// Small synthetic-scene generator for localisation tests and benchmarks
// (independent of engine/sim): a rig of upward-looking Kannala-Brandt
// fisheye cameras, random targets projected through the camera models with
// pixel noise, misses, clutter and a bird seen by one camera.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/localization/localizer.h"

namespace skywatch::testing {

struct SyntheticRigOptions {
  int num_cameras = 4;
  int image_size_px = 1024;
  double fov_deg = 160.0;
  // Camera centres: random in a disc, pairwise at least min_spacing_m apart,
  // at most max_spread_m from each other.
  double min_spacing_m = 10.0;
  double max_spread_m = 40.0;
  double max_tilt_deg = 8.0;  // random tilt of the optical axis from the zenith
};

struct SyntheticSceneOptions {
  int min_targets = 1;
  int max_targets = 10;
  // Targets: direction from the rig centroid and distance to it.
  double min_elevation_deg = 10.0;
  double max_elevation_deg = 85.0;
  double min_distance_m = 20.0;
  double max_distance_m = 120.0;
  double pixel_sigma_px = 0.5;
  double miss_probability = 0.1;
  int clutter_per_camera = 2;  // uniform false candidates inside the field of view
  bool bird = true;            // one near object seen by one camera only
};

// Source of a candidate: target index, or one of these.
inline constexpr int kClutter = -1;
inline constexpr int kBird = -2;

struct SyntheticFrame {
  std::vector<Eigen::Vector3d> targets;
  FrameCandidates candidates;             // shuffled per camera
  std::vector<std::vector<int>> sources;  // parallel to candidates.pixels
  // Cameras in which each target was detected (not missed), ascending.
  std::vector<std::vector<int>> detected_in;
};

Rig MakeFisheyeRig(const SyntheticRigOptions& options, std::uint64_t seed);

SyntheticFrame MakeFrame(const Rig& rig, const SyntheticSceneOptions& options,
                         std::mt19937_64* rng);

}  // namespace skywatch::testing
