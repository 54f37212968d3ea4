#pragma once
// A synthetic calibration flight for tests and benchmarks: fisheye cameras
// on the ground looking up, a lamp flown over them along a smooth random
// path, its spots projected through the camera models with pixel noise,
// gross outliers and false lights, and measured baselines with an error.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/calibration/extrinsic_calibration.h"
#include "engine/camera/rig.h"
#include "engine/core/observation.h"

namespace skywatch {

struct SyntheticFlightOptions {
  int num_cameras = 3;
  int num_frames = 2000;
  double frame_rate_hz = 10.0;
  double noise_px = 0.3;
  double outlier_fraction = 0.05;      // spots replaced by a random pixel
  double false_light_fraction = 0.03;  // frames with an extra light in one camera
  double baseline_error_m = 0.01;      // each measured baseline is off by +-this
  // Cameras: random layout with every pairwise distance in [min, max]; or,
  // with line_spacing_m > 0, on a line with that spacing.
  double min_baseline_m = 5.0;
  double max_baseline_m = 30.0;
  double line_spacing_m = 0.0;
  double fov_deg = 160.0;
  double max_tilt_deg = 10.0;
  // Lamp: heights and horizontal reach around the array's centre.
  double min_height_m = 15.0;
  double max_height_m = 45.0;
  double reach_m = 40.0;
  std::uint64_t seed = 1;
};

struct SyntheticFlight {
  Rig truth;               // poses in the simulator's world (ENU)
  Rig intrinsics;          // the same cameras without poses (calibration input)
  Rig truth_in_reference;  // truth re-expressed in camera 0's frame
  std::vector<Observation2d> spots;
  std::vector<MeasuredBaseline> baselines;     // camera 0 to each other camera
  std::vector<Eigen::Vector3d> lamp_in_world;  // one per frame
};

SyntheticFlight MakeSyntheticFlight(const SyntheticFlightOptions& options);

// A ~160 degree Kannala-Brandt fisheye, 1024 x 1024 (as the seed's cameras).
Camera MakeTestFisheye(double fov_deg = 160.0);

}  // namespace skywatch
