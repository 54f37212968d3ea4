#pragma once
// Rows of the spec's CSV files as plain values (../shared/spec/interfaces.md).
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/target_class.h"
#include "engine/core/types.h"

namespace skywatch {

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// One 2D candidate or spot: observations.csv / spots.csv / detections.csv.
struct Observation2d {
  FrameIndex frame = 0;
  double t = 0.0;
  CameraId camera;
  double x = 0.0, y = 0.0;            // raw pixels
  double w = kNoValue, h = kNoValue;  // optional bounding box
  double score = kNoValue;
  // The candidate's per-camera class (docs/classification.md), set by the
  // classifier of the per-camera detect stage; class_score NaN = not
  // classified (then no writer prints a class column).
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = kNoValue;  // probability of target_class, in [0, 1]
  int tracklet = -1;              // per-camera tracklet id (stable within one camera), -1: none
  // Settled probabilities of the tracklet, indexed by TargetClass (unknown =
  // the model's clutter), for fusion across cameras; NaN when not classified.
  std::array<double, kNumTargetClasses> class_probabilities{kNoValue, kNoValue, kNoValue, kNoValue};
  bool HasBox() const { return std::isfinite(w) && std::isfinite(h); }
  bool HasClass() const { return std::isfinite(class_score); }
};

// tracks.csv
struct TrackRow {
  FrameIndex frame = 0;
  double t = 0.0;
  TrackId track_id = 0;
  double x = 0, y = 0, z = 0;
  double vx = 0, vy = 0, vz = 0;
  // The track's class and its probability (spec "Target classes"; a file
  // without the columns reads as unknown, 1: no class evidence).
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = 1.0;
};

// points.csv
struct PointRow {
  FrameIndex frame = 0;
  double t = 0.0;
  double x = 0, y = 0, z = 0;
  int n_views = 0;
  double reproj_rms_px = 0.0;
};

// gt.csv
struct GtRow {
  FrameIndex frame = 0;
  double t = 0.0;
  std::string uav_id;
  double x = 0, y = 0, z = 0;
};

}  // namespace skywatch
