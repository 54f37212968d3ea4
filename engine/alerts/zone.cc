#include "engine/alerts/zone.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skywatch::alerts {
namespace {

struct Interval {
  double lo, hi;
};

double Cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

bool Finite(double v) { return std::isfinite(v); }

// Do the closed segments ab and cd intersect?
bool SegmentsIntersect(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const auto orient = [](const Point2& p, const Point2& q, const Point2& r) {
    const double v = Cross(q[0] - p[0], q[1] - p[1], r[0] - p[0], r[1] - p[1]);
    return (v > 0) - (v < 0);
  };
  const auto on = [](const Point2& p, const Point2& q, const Point2& r) {  // r on pq, collinear
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) &&
           std::min(p[1], q[1]) <= r[1] && r[1] <= std::max(p[1], q[1]);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) ||
         (o4 == 0 && on(c, d, b));
}

// Crossing-number test; a point on an edge may count either way.
bool PolygonContains(const std::vector<Point2>& poly, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& pi = poly[i];
    const auto& pj = poly[j];
    if ((pi[1] > y) != (pj[1] > y) && x < (pj[0] - pi[0]) * (y - pi[1]) / (pj[1] - pi[1]) + pi[0]) {
      inside = !inside;
    }
  }
  return inside;
}

bool ShapeContains(const Zone& zone, double x, double y) {
  if (const auto* c = std::get_if<CylinderShape>(&zone.shape)) {
    return std::hypot(x - c->center[0], y - c->center[1]) <= c->radius;
  }
  return PolygonContains(std::get<PrismShape>(zone.shape).polygon, x, y);
}

// Sorted, disjoint parameter intervals within [0, h] where the horizontal
// projection of p + v s is inside the shape.
std::vector<Interval> InsideXy(const Zone& zone, const Point3& p, const Point3& v, double h) {
  std::vector<Interval> out;
  if (const auto* c = std::get_if<CylinderShape>(&zone.shape)) {
    const double dx = p[0] - c->center[0], dy = p[1] - c->center[1];
    const double a = v[0] * v[0] + v[1] * v[1];
    const double cc = dx * dx + dy * dy - c->radius * c->radius;
    if (a < 1e-18) {
      if (cc <= 0) out.push_back({0, h});
      return out;
    }
    const double b = 2 * (dx * v[0] + dy * v[1]);
    const double disc = b * b - 4 * a * cc;
    if (disc < 0) return out;
    const double root = std::sqrt(disc);
    const double lo = std::max(0.0, (-b - root) / (2 * a));
    const double hi = std::min(h, (-b + root) / (2 * a));
    if (lo <= hi) out.push_back({lo, hi});
    return out;
  }
  // Prism: split [0, h] where the path crosses an edge; each piece is wholly
  // inside or outside, decided at its midpoint.
  const auto& poly = std::get<PrismShape>(zone.shape).polygon;
  std::vector<double> cuts = {0.0, h};
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double ex = poly[i][0] - poly[j][0], ey = poly[i][1] - poly[j][1];
    const double denom = Cross(v[0], v[1], ex, ey);
    if (std::abs(denom) < 1e-15) continue;  // parallel: the midpoints decide
    const double ax = poly[j][0] - p[0], ay = poly[j][1] - p[1];
    const double s = Cross(ax, ay, ex, ey) / denom;
    const double u = Cross(ax, ay, v[0], v[1]) / denom;
    if (u >= 0 && u <= 1 && s > 0 && s < h) cuts.push_back(s);
  }
  std::sort(cuts.begin(), cuts.end());
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    const double m = b > a ? 0.5 * (a + b) : a;
    if (!ShapeContains(zone, p[0] + v[0] * m, p[1] + v[1] * m)) continue;
    if (!out.empty() && out.back().hi >= a) {
      out.back().hi = b;
    } else {
      out.push_back({a, b});
    }
  }
  return out;
}

}  // namespace

void Zone::Check() const {
  const std::string where = "zone '" + id + "': ";
  if (id.empty()) throw std::invalid_argument("zone: id must not be empty");
  if (!Finite(z_min) || !Finite(z_max) || z_min >= z_max) {
    throw std::invalid_argument(where + "z_min must be below z_max (both finite)");
  }
  try {
    class_rule.Check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + e.what());
  }
  if (const auto* c = std::get_if<CylinderShape>(&shape)) {
    if (!Finite(c->center[0]) || !Finite(c->center[1])) {
      throw std::invalid_argument(where + "center must be finite");
    }
    if (!Finite(c->radius) || c->radius <= 0) {
      throw std::invalid_argument(where + "radius must be > 0");
    }
    return;
  }
  const auto& poly = std::get<PrismShape>(shape).polygon;
  if (poly.size() < 3) throw std::invalid_argument(where + "polygon needs at least 3 vertices");
  double area2 = 0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if (!Finite(poly[i][0]) || !Finite(poly[i][1])) {
      throw std::invalid_argument(where + "polygon vertices must be finite");
    }
    area2 += Cross(poly[j][0], poly[j][1], poly[i][0], poly[i][1]);
  }
  if (std::abs(area2) < 1e-9) throw std::invalid_argument(where + "polygon has zero area");
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (SegmentsIntersect(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n])) {
        throw std::invalid_argument(where + "polygon edges " + std::to_string(i) + " and " +
                                    std::to_string(j) + " cross (not a simple polygon)");
      }
    }
  }
}

bool Contains(const Zone& zone, const Point3& point) {
  return point[2] >= zone.z_min && point[2] <= zone.z_max &&
         ShapeContains(zone, point[0], point[1]);
}

std::optional<double> EntryTime(const Zone& zone, const Point3& position, const Point3& velocity,
                                double horizon_s) {
  if (!(horizon_s >= 0)) return std::nullopt;
  if (Contains(zone, position)) return 0.0;
  // The altitude band along the path.
  Interval z{0, horizon_s};
  if (std::abs(velocity[2]) < 1e-12) {
    if (position[2] < zone.z_min || position[2] > zone.z_max) return std::nullopt;
  } else {
    const double s1 = (zone.z_min - position[2]) / velocity[2];
    const double s2 = (zone.z_max - position[2]) / velocity[2];
    z = {std::max(0.0, std::min(s1, s2)), std::min(horizon_s, std::max(s1, s2))};
    if (z.lo > z.hi) return std::nullopt;
  }
  for (const Interval& xy : InsideXy(zone, position, velocity, horizon_s)) {
    const double lo = std::max(xy.lo, z.lo);
    if (lo <= std::min(xy.hi, z.hi)) return lo;
  }
  return std::nullopt;
}

}  // namespace skywatch::alerts
