#pragma once
// Where one more camera would help most (docs/planning.md): a greedy search
// over positions on the ground within an area and tilts, for the camera
// that shrinks the median bound (RMS, all altitudes pooled) over the cells
// the layout already covers. Coarse to fine: every tilt and azimuth at
// position_grid x position_grid positions, then refine_rounds rounds of a
// 3 x 3 neighbourhood at half the step around the best, each scored on an
// evaluation_grid x evaluation_grid grid per altitude; the winner is then
// measured on the plan's own grid (before / after medians).
#include <vector>

#include "engine/planning/plan.h"

namespace skywatch::planning {

struct GroundArea {
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;
};

struct SuggestionOptions {
  // Where the camera may stand; default (nullopt) the plan's grid square.
  std::optional<GroundArea> area;
  // Height of the camera (world z); default the mean of the cameras'.
  std::optional<double> height_m;
  int position_grid = 9;
  int refine_rounds = 3;
  std::vector<double> tilts_deg = {0, 10, 20, 30};
  int azimuths = 8;  // tilt directions, evenly from north, for every tilt > 0
  int evaluation_grid = 24;
  int lens_of_camera = 0;                     // the new camera's lens is this camera's
  void Check(std::size_t num_cameras) const;  // throws InputError
};

struct Suggestion {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double tilt_deg = 0, tilt_azimuth_deg = 0;  // sim::LookUpRotation's convention
  PlannedCamera camera;
  // On the plan's grid, over the cells covered before: median bound RMS.
  double median_before_m = 0, median_after_m = 0;
  struct PerAltitude {
    double altitude_m = 0;
    double median_before_m = 0, median_after_m = 0;
    double covered_before = 0, covered_after = 0;  // fractions of the cells
  };
  std::vector<PerAltitude> altitudes;
  int layouts_evaluated = 0;
};

// nullopt when the layout covers no cell (nothing to improve the median of).
std::optional<Suggestion> SuggestCamera(const std::vector<PlannedCamera>& cameras, const Plan& plan,
                                        const SuggestionOptions& options);

}  // namespace skywatch::planning
