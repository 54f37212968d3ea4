#pragma once
// Rows of the spec's CSV files as plain values (../shared/spec/interfaces.md).
#include <cmath>
#include <limits>
#include <string>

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
  bool HasBox() const { return std::isfinite(w) && std::isfinite(h); }
};

// tracks.csv
struct TrackRow {
  FrameIndex frame = 0;
  double t = 0.0;
  TrackId track_id = 0;
  double x = 0, y = 0, z = 0;
  double vx = 0, vy = 0, vz = 0;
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
