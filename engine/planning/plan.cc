#include "engine/planning/plan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "engine/core/error.h"

namespace skywatch::planning {

void PlanOptions::Check() const {
  if (!(pixel_sigma_px > 0 && std::isfinite(pixel_sigma_px)))
    throw InputError("pixel sigma must be > 0 px");
  if (altitudes_m.empty()) throw InputError("altitudes: at least one altitude is needed");
  for (double a : altitudes_m) {
    if (!std::isfinite(a)) throw InputError("altitudes: not a finite number");
  }
  if (!(extent_m > 0 && std::isfinite(extent_m))) throw InputError("extent must be > 0 m");
  if (centre_m && !centre_m->allFinite()) throw InputError("centre: not a finite point");
  if (grid < 1 || grid > 4000)
    throw InputError("grid must be in [1, 4000] cells a side (got " + std::to_string(grid) + ")");
  target.Check();
}

GridFrame GridAround(const std::vector<PlannedCamera>& cameras, const PlanOptions& options) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const PlannedCamera& c : cameras) centre += c.world_from_cam.translation;
  if (!cameras.empty()) centre /= static_cast<double>(cameras.size());
  if (options.centre_m) centre.head<2>() = *options.centre_m;
  GridFrame grid;
  grid.n = options.grid;
  grid.step_m = options.extent_m / options.grid;
  grid.x_min = centre.x() - 0.5 * options.extent_m;
  grid.y_min = centre.y() - 0.5 * options.extent_m;
  return grid;
}

Summary Summarise(std::vector<double> values) {
  Summary s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(pos);
    const auto hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.min = values.front();
  s.max = values.back();
  s.median = at(0.5);
  s.p90 = at(0.9);
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  return s;
}

std::vector<double> CoveredValues(const std::vector<std::optional<double>>& cells) {
  std::vector<double> out;
  out.reserve(cells.size());
  for (const auto& c : cells) {
    if (c) out.push_back(*c);
  }
  return out;
}

AltitudeSlice MakeSlice(const std::vector<PlannedCamera>& cameras, const GridFrame& grid,
                        double altitude_m, const PlanOptions& options) {
  AltitudeSlice slice;
  slice.altitude_m = altitude_m;
  const std::size_t cells = static_cast<std::size_t>(grid.n) * grid.n;
  slice.views.assign(cells, 0);
  slice.detectable_views.assign(cells, 0);
  slice.bound_rms_m.assign(cells, std::nullopt);
  slice.bound_worst_axis_m.assign(cells, std::nullopt);
  const double min_pixels = options.target.min_pixels;
  int blind = 0;
  for (int j = 0; j < grid.n; ++j) {
    for (int i = 0; i < grid.n; ++i) {
      const Eigen::Vector3d point = grid.PointAt(j, i, altitude_m);
      const std::size_t k = static_cast<std::size_t>(j) * grid.n + i;
      Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
      for (const PlannedCamera& camera : cameras) {
        const auto view = ViewOf(camera, point);
        if (!view) continue;
        ++slice.views[k];
        if (PixelsOnTarget(*view, options.target.size_m) >= min_pixels) ++slice.detectable_views[k];
        information += ViewInformation(*view, options.pixel_sigma_px);
      }
      const auto bound = slice.views[k] >= 2 ? BoundFromInformation(information) : std::nullopt;
      if (!bound) {
        ++blind;
        continue;
      }
      slice.bound_rms_m[k] = bound->rms_m;
      slice.bound_worst_axis_m[k] = bound->worst_axis_m;
    }
  }
  slice.blind_fraction = static_cast<double>(blind) / static_cast<double>(cells);
  slice.rms = Summarise(CoveredValues(slice.bound_rms_m));
  slice.worst_axis = Summarise(CoveredValues(slice.bound_worst_axis_m));
  return slice;
}

Plan MakePlan(const std::vector<PlannedCamera>& cameras, const PlanOptions& options) {
  options.Check();
  Plan plan;
  plan.options = options;
  plan.grid = GridAround(cameras, options);
  for (const PlannedCamera& c : cameras)
    plan.detection_ranges.push_back(DetectionRangeOf(c.camera, options.target));
  for (double altitude : options.altitudes_m)
    plan.slices.push_back(MakeSlice(cameras, plan.grid, altitude, options));
  return plan;
}

}  // namespace skywatch::planning
