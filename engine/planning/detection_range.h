#pragma once
// How far a camera detects a drone of a given size: the pixels across the
// target, from the same projection Jacobian as the bound (docs/planning.md).
// The target is a disc of diameter size_m facing the camera; J maps a
// displacement across the ray to pixels, so the disc covers an ellipse of
// diameters size_m * s1, size_m * s2 (s the singular values of J) and the
// pixels across it are size_m * sqrt(s1 * s2), the diameter of the circle of
// the same area. A central projection's J falls as 1/range, so the range at
// which the target spans min_pixels along a ray is size_m * s(1 m) / min_pixels.
#include "engine/planning/coverage.h"

namespace skywatch::planning {

struct TargetSpec {
  double size_m = 0.35;     // the demo's smallest UAV class: 350 mm wheelbase
  double min_pixels = 3.0;  // pixels across a target the detector still finds
  void Check() const;       // throws InputError naming the field
};

double PixelsOnTarget(const PointView& view, double size_m);

struct DetectionRange {
  double on_axis_m = 0.0;
  // At the edge of the field along the image's x axis: MaxFieldAngle, or
  // the largest field angle still inside the image when the sensor cuts the
  // image circle (edge_field_angle_deg says which).
  double field_edge_m = 0.0;
  double edge_field_angle_deg = 0.0;
};
DetectionRange DetectionRangeOf(const Camera& camera, const TargetSpec& target);

}  // namespace skywatch::planning
