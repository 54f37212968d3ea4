#pragma once
// Protected zones: 3D volumes in the world frame (z up), a vertical prism over
// a simple polygon or a vertical cylinder, each between two altitudes.
// Geometry only: containment, and the earliest time a point moving at a
// constant velocity is inside (the "will enter within T s" rule).
#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/alerts/class_rule.h"

namespace skywatch::alerts {

using Point3 = std::array<double, 3>;
using Point2 = std::array<double, 2>;

// A simple polygon (no self-intersections; either winding), closed implicitly.
struct PrismShape {
  std::vector<Point2> polygon;
};

struct CylinderShape {
  Point2 center{};
  double radius = 0;
};

struct Zone {
  std::string id;
  std::variant<PrismShape, CylinderShape> shape;
  double z_min = 0;  // metres, world z (up); the band is inclusive
  double z_max = 0;
  // The tracks it alerts on, by class (default: drone, and unknown with a
  // score of at least 0.5).
  ClassRule class_rule{};
  // Throws std::invalid_argument naming the bad field: empty id, a polygon of
  // fewer than 3 vertices, zero area or self-intersecting, a radius <= 0,
  // z_min >= z_max, a non-finite number, a bad class rule.
  void Check() const;
};

// Is the point inside the closed volume?
bool Contains(const Zone& zone, const Point3& point);

// The earliest s in [0, horizon_s] at which `position + velocity * s` is inside
// the zone; 0 when it already is; nullopt when it does not get there in time.
std::optional<double> EntryTime(const Zone& zone, const Point3& position, const Point3& velocity,
                                double horizon_s);

}  // namespace skywatch::alerts
