#pragma once
// The coverage and accuracy plan of a layout (docs/planning.md): per
// altitude a square grid of points, and at each the cameras that see it,
// the Cramer-Rao bound of its position (coverage.h), the cameras that see
// a drone of the target size with enough pixels (detection_range.h), and
// summary statistics over the covered cells.
//
// The grid is centred on the mean of the camera centres (x, y), or on
// `centre_m` when given (two layouts compared over the same square), extent_m on
// a side, n x n cells; cell (row j, column i) is the point
//   x = x_min + (i + 0.5) * step,  y = y_min + (j + 0.5) * step,  z = altitude
// in the rig's world frame (z up: the simulator's and a site frame's ENU).
#include <optional>
#include <vector>

#include "engine/planning/coverage.h"
#include "engine/planning/detection_range.h"

namespace skywatch::planning {

struct PlanOptions {
  double pixel_sigma_px = 0.5;  // the localiser's default
  std::vector<double> altitudes_m = {5, 20, 50, 100};
  double extent_m = 200.0;
  int grid = 100;
  std::optional<Eigen::Vector2d> centre_m;  // the grid's centre (x, y); none: the cameras' mean
  TargetSpec target;
  void Check() const;  // throws InputError naming the option
};

struct GridFrame {
  double x_min = 0.0, y_min = 0.0, step_m = 0.0;
  int n = 0;
  Eigen::Vector3d PointAt(int row, int column, double altitude) const {
    return {x_min + (column + 0.5) * step_m, y_min + (row + 0.5) * step_m, altitude};
  }
};
// The grid of `options` around the cameras' mean centre.
GridFrame GridAround(const std::vector<PlannedCamera>& cameras, const PlanOptions& options);

// Statistics of a set of values (empty set: count 0, the rest 0).
struct Summary {
  int count = 0;
  double min = 0, median = 0, mean = 0, p90 = 0, max = 0;
};
Summary Summarise(std::vector<double> values);

struct AltitudeSlice {
  double altitude_m = 0.0;
  // Row-major, n * n, cell (j, i) at j * n + i.
  std::vector<int> views;
  std::vector<int> detectable_views;               // views with >= target.min_pixels on target
  std::vector<std::optional<double>> bound_rms_m;  // nullopt: blind
  std::vector<std::optional<double>> bound_worst_axis_m;
  double blind_fraction = 0.0;  // cells with no bound
  Summary rms, worst_axis;      // over the covered cells
};

struct Plan {
  PlanOptions options;
  GridFrame grid;
  std::vector<DetectionRange> detection_ranges;  // rig order
  std::vector<AltitudeSlice> slices;             // options.altitudes_m order
};

Plan MakePlan(const std::vector<PlannedCamera>& cameras, const PlanOptions& options);
AltitudeSlice MakeSlice(const std::vector<PlannedCamera>& cameras, const GridFrame& grid,
                        double altitude_m, const PlanOptions& options);

// The bounds of a slice's covered cells (the values its `rms` summarises).
std::vector<double> CoveredValues(const std::vector<std::optional<double>>& cells);

}  // namespace skywatch::planning
