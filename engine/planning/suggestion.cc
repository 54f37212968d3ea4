#include "engine/planning/suggestion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/core/error.h"
#include "engine/sim/scenario.h"

namespace skywatch::planning {
namespace {

// sqrt(trace(F^-1)) of a symmetric positive definite 3x3 information
// matrix, from its cofactors (no eigen-decomposition on the search's path).
double RmsOfInformation(const Eigen::Matrix3d& f) {
  const double det = f.determinant();
  if (!(det > 0)) return std::numeric_limits<double>::infinity();
  const double trace_adjugate = f(1, 1) * f(2, 2) - f(1, 2) * f(2, 1) + f(0, 0) * f(2, 2) -
                                f(0, 2) * f(2, 0) + f(0, 0) * f(1, 1) - f(0, 1) * f(1, 0);
  return std::sqrt(trace_adjugate / det);
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

struct Pose {
  double x = 0, y = 0, tilt_deg = 0, azimuth_deg = 0;
};

// The cells the layout covers on the evaluation grid, with their
// information and bound: the objective's fixed set.
struct EvaluationCell {
  Eigen::Vector3d point;
  Eigen::Matrix3d information;
  double rms_before_m;
};

class Objective {
 public:
  Objective(const std::vector<PlannedCamera>& cameras, const Plan& plan,
            const SuggestionOptions& options) {
    PlanOptions coarse = plan.options;
    coarse.grid = options.evaluation_grid;
    const GridFrame grid = GridAround(cameras, coarse);
    for (double altitude : plan.options.altitudes_m) {
      for (int j = 0; j < grid.n; ++j) {
        for (int i = 0; i < grid.n; ++i) {
          const Eigen::Vector3d point = grid.PointAt(j, i, altitude);
          const PointCoverage c = CoverageAt(cameras, point, plan.options.pixel_sigma_px);
          if (c.bound) cells_.push_back({point, c.information, c.bound->rms_m});
        }
      }
    }
    sigma_px_ = plan.options.pixel_sigma_px;
  }
  bool empty() const { return cells_.empty(); }
  double MedianWith(const PlannedCamera& camera) const {
    std::vector<double> rms(cells_.size());
    for (std::size_t k = 0; k < cells_.size(); ++k) {
      const auto view = ViewOf(camera, cells_[k].point);
      rms[k] = view ? RmsOfInformation(cells_[k].information + ViewInformation(*view, sigma_px_))
                    : cells_[k].rms_before_m;
    }
    return Median(std::move(rms));
  }

 private:
  std::vector<EvaluationCell> cells_;
  double sigma_px_ = 0.5;
};

std::vector<std::pair<double, double>> Orientations(const SuggestionOptions& o) {
  std::vector<std::pair<double, double>> out;
  for (double tilt : o.tilts_deg) {
    if (tilt == 0) {
      out.emplace_back(0.0, 0.0);
      continue;
    }
    for (int a = 0; a < o.azimuths; ++a) out.emplace_back(tilt, 360.0 * a / o.azimuths);
  }
  return out;
}

}  // namespace

void SuggestionOptions::Check(std::size_t num_cameras) const {
  if (area && !(area->x_max > area->x_min && area->y_max > area->y_min))
    throw InputError("area: x_max must exceed x_min and y_max y_min");
  if (height_m && !std::isfinite(*height_m)) throw InputError("camera height: not finite");
  if (position_grid < 1) throw InputError("suggestion position grid must be >= 1");
  if (refine_rounds < 0) throw InputError("suggestion refine rounds must be >= 0");
  if (evaluation_grid < 1) throw InputError("suggestion evaluation grid must be >= 1");
  if (azimuths < 1) throw InputError("suggestion azimuths must be >= 1");
  if (tilts_deg.empty()) throw InputError("suggestion: at least one tilt");
  for (double t : tilts_deg) {
    if (!(t >= 0 && t <= 90)) throw InputError("suggestion tilts must be in [0, 90] degrees");
  }
  if (lens_of_camera < 0 || static_cast<std::size_t>(lens_of_camera) >= num_cameras)
    throw InputError("suggestion lens: no camera " + std::to_string(lens_of_camera));
}

std::optional<Suggestion> SuggestCamera(const std::vector<PlannedCamera>& cameras, const Plan& plan,
                                        const SuggestionOptions& options) {
  options.Check(cameras.size());
  const Objective objective(cameras, plan, options);
  if (objective.empty()) return std::nullopt;

  GroundArea area;
  if (options.area) {
    area = *options.area;
  } else {
    const double extent = plan.grid.step_m * plan.grid.n;
    area = {plan.grid.x_min, plan.grid.y_min, plan.grid.x_min + extent, plan.grid.y_min + extent};
  }
  double height = 0.0;
  for (const PlannedCamera& c : cameras) height += c.world_from_cam.translation.z();
  height = options.height_m.value_or(height / static_cast<double>(cameras.size()));
  const Camera& lens = cameras[static_cast<std::size_t>(options.lens_of_camera)].camera;
  const auto camera_at = [&](const Pose& p) {
    Rigid3d pose;
    pose.rotation = sim::LookUpRotation(p.tilt_deg, p.azimuth_deg, 0.0);
    pose.translation = Eigen::Vector3d(p.x, p.y, height);
    return MakePlannedCamera(lens, pose);
  };

  const auto orientations = Orientations(options);
  Pose best;
  double best_median = std::numeric_limits<double>::infinity();
  int evaluated = 0;
  const auto try_position = [&](double x, double y) {
    x = std::clamp(x, area.x_min, area.x_max);
    y = std::clamp(y, area.y_min, area.y_max);
    for (const auto& [tilt, azimuth] : orientations) {
      const Pose pose{x, y, tilt, azimuth};
      const double median = objective.MedianWith(camera_at(pose));
      ++evaluated;
      if (median < best_median) {
        best_median = median;
        best = pose;
      }
    }
  };
  const int n = options.position_grid;
  double step_x = n > 1 ? (area.x_max - area.x_min) / (n - 1) : 0.0;
  double step_y = n > 1 ? (area.y_max - area.y_min) / (n - 1) : 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (n == 1) {
        try_position(0.5 * (area.x_min + area.x_max), 0.5 * (area.y_min + area.y_max));
      } else {
        try_position(area.x_min + i * step_x, area.y_min + j * step_y);
      }
    }
  }
  for (int round = 0; round < options.refine_rounds; ++round) {
    step_x *= 0.5;
    step_y *= 0.5;
    const Pose centre = best;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di != 0 || dj != 0) try_position(centre.x + di * step_x, centre.y + dj * step_y);
      }
    }
  }

  Suggestion s;
  s.camera = camera_at(best);
  s.position = s.camera.world_from_cam.translation;
  s.tilt_deg = best.tilt_deg;
  s.tilt_azimuth_deg = best.azimuth_deg;
  s.layouts_evaluated = evaluated;
  std::vector<PlannedCamera> with = cameras;
  with.push_back(s.camera);
  std::vector<double> before_all, after_all;
  for (const AltitudeSlice& before : plan.slices) {
    const AltitudeSlice after = MakeSlice(with, plan.grid, before.altitude_m, plan.options);
    std::vector<double> b, a;
    for (std::size_t k = 0; k < before.bound_rms_m.size(); ++k) {
      if (!before.bound_rms_m[k]) continue;
      b.push_back(*before.bound_rms_m[k]);
      // An extra view only adds information: the cell stays covered.
      a.push_back(after.bound_rms_m[k].value_or(*before.bound_rms_m[k]));
    }
    before_all.insert(before_all.end(), b.begin(), b.end());
    after_all.insert(after_all.end(), a.begin(), a.end());
    s.altitudes.push_back({before.altitude_m, Summarise(b).median, Summarise(a).median,
                           1.0 - before.blind_fraction, 1.0 - after.blind_fraction});
  }
  s.median_before_m = Summarise(before_all).median;
  s.median_after_m = Summarise(after_all).median;
  return s;
}

}  // namespace skywatch::planning
