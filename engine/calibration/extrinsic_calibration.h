#pragma once
// Extrinsic self-calibration of the camera array from a lamp flown through
// its field of view (the seed's method, on bearing vectors):
//   1. every spot -> unit bearing through its camera's intrinsics;
//   2. relative pose of a camera to an already calibrated one (first the
//      reference) from the essential matrix, RANSAC on angular epipolar
//      errors, SVD + cheirality; cameras that share few spots with the
//      reference are chained through the camera they share most with, the
//      scale of each new link taken from the lamp's triangulated depths;
//   3. triangulation of the lamp in every frame (outliers and false lights
//      rejected per frame by their angular error);
//   4. bundle adjustment of all poses and points (Cauchy loss, gauge fixed
//      by the reference pose and one baseline's length), optionally with the
//      intrinsics;
//   5. metric scale from the measured baselines (least squares).
// The result is in the reference camera's frame (first camera of the rig,
// identity pose).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"

namespace skywatch {

// A measured distance between two camera centres (metres).
struct MeasuredBaseline {
  CameraId a;
  CameraId b;
  double distance_m = 0.0;
};

// Progress of a calibration run: the stage ("bearings", "pairwise",
// "bundle_adjustment", "scale", "done") and the fraction of the whole run
// done (0..1, non-decreasing; "done" is 1). Called on the calling thread; the
// server turns it into engine/events CalibrationProgress events.
using CalibrationProgressFn = std::function<void(const std::string& stage, double fraction)>;

struct ExtrinsicOptions {
  // Angular inlier gate, in pixels of each camera (converted with its
  // PixelAngle()): used by RANSAC and to accept a spot into a point.
  double inlier_threshold_px = 3.0;
  // Scale of the Cauchy loss in bundle adjustment, pixels.
  double loss_scale_px = 1.0;
  // Fewest spots a camera must share with a calibrated one to be linked.
  int min_common_frames = 30;
  int ransac_max_trials = 2000;
  double ransac_confidence = 0.9999;
  std::uint64_t seed = 0;
  // Rounds of (classify spots -> bundle adjustment).
  int ba_rounds = 3;
  int ba_max_iterations = 100;
  // Also refine each camera's intrinsics in the last round (KB: k2nd kept).
  bool refine_intrinsics = false;
  // The image is split into coverage_grid x coverage_grid cells for the
  // coverage figure of the report.
  int coverage_grid = 16;
  int num_threads = 1;
  CalibrationProgressFn progress;  // optional

  void Check() const;  // throws std::invalid_argument naming the field
};

struct CameraCalibrationReport {
  CameraId id;
  bool calibrated = false;
  std::string status;  // "reference", "calibrated" or why it failed
  CameraId linked_to;  // camera whose essential matrix gave its first pose
  double reproj_rms_px = kNoValue;
  int num_spots = 0;       // spots of this camera in the input
  int inliers = 0;         // spots used in the final bundle adjustment
  int outliers = 0;        // num_spots - inliers
  int ransac_inliers = 0;  // of its essential matrix
  double coverage = 0.0;   // fraction of the image's field of view with inliers
};

struct BaselineReport {
  CameraId a;
  CameraId b;
  double measured_m = 0.0;
  double calibrated_m = kNoValue;  // NaN if a camera is not calibrated
};

// The lamp's triangulated position in one frame (reference frame, metres).
struct LampPoint {
  FrameIndex frame = 0;
  double t = 0.0;
  double x = 0, y = 0, z = 0;
  int n_views = 0;
};

struct ExtrinsicResult {
  Rig rig;  // input rig with poses set (cameras that failed: no pose)
  std::vector<CameraCalibrationReport> cameras;  // rig order
  std::vector<BaselineReport> baselines;         // input order
  std::vector<LampPoint> points;
  bool metric_scale = false;      // false: no baseline between calibrated cameras
  double scale_rms_m = kNoValue;  // RMS of (calibrated - measured) baselines
};

// Throws InputError for bad input (fewer than two cameras, a spot or a
// baseline naming an unknown camera, a non-positive baseline). A camera that
// cannot be calibrated is reported, not thrown.
ExtrinsicResult CalibrateExtrinsics(const Rig& rig, const std::vector<Observation2d>& spots,
                                    const std::vector<MeasuredBaseline>& baselines,
                                    const ExtrinsicOptions& options = {});

}  // namespace skywatch
