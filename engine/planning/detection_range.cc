#include "engine/planning/detection_range.h"

#include <cmath>

#include "engine/core/error.h"

namespace skywatch::planning {
namespace {

// sqrt(s1 * s2) of a 2x3 Jacobian: det(J J^T)^(1/4).
double GeometricMeanScale(const Eigen::Matrix<double, 2, 3>& jacobian) {
  const double det = (jacobian * jacobian.transpose()).determinant();
  return det > 0 ? std::sqrt(std::sqrt(det)) : 0.0;
}

// Range along the camera-frame direction `ray` at which the target spans
// min_pixels; nullopt where the ray does not project into the image.
std::optional<double> RangeAlong(const Camera& camera, const Eigen::Vector3d& ray,
                                 const TargetSpec& target) {
  Eigen::Matrix<double, 2, 3> jacobian;
  const auto pixel = camera.ImgFromCam(ray.normalized(), &jacobian);
  if (!pixel || !camera.InImage(*pixel)) return std::nullopt;
  return target.size_m * GeometricMeanScale(jacobian) / target.min_pixels;
}

}  // namespace

void TargetSpec::Check() const {
  if (!(size_m > 0 && std::isfinite(size_m))) throw InputError("target size must be > 0 m");
  if (!(min_pixels > 0 && std::isfinite(min_pixels)))
    throw InputError("minimum pixels on target must be > 0");
}

double PixelsOnTarget(const PointView& view, double size_m) {
  return size_m * GeometricMeanScale(view.jacobian);
}

DetectionRange DetectionRangeOf(const Camera& camera, const TargetSpec& target) {
  DetectionRange range;
  range.on_axis_m = RangeAlong(camera, Eigen::Vector3d::UnitZ(), target).value_or(0.0);
  const auto along = [](double theta) {
    return Eigen::Vector3d(std::sin(theta), 0.0, std::cos(theta));
  };
  // The field's edge, or where the image ends first (a circle cut by the
  // sensor): the largest field angle along x that is still in the image.
  double lo = 0.0, hi = camera.MaxFieldAngle() * (1.0 - 1e-9);
  if (!RangeAlong(camera, along(hi), target)) {
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (RangeAlong(camera, along(mid), target) ? lo : hi) = mid;
    }
    hi = lo;
  }
  range.edge_field_angle_deg = hi * 180.0 / M_PI;
  range.field_edge_m = RangeAlong(camera, along(hi), target).value_or(0.0);
  return range;
}

}  // namespace skywatch::planning
