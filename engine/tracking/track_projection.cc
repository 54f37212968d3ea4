#include "engine/tracking/track_projection.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace skywatch {

std::vector<ProjectedPrediction> ProjectPredictions(
    const RigCamera& camera, const std::vector<TrackPrediction>& predictions) {
  std::vector<ProjectedPrediction> out;
  if (!camera.world_from_cam) return out;
  const Rigid3d cam_from_world = camera.world_from_cam->Inverse();
  for (const TrackPrediction& p : predictions) {
    const Eigen::Vector3d ray = cam_from_world * p.position;
    const double range = ray.norm();
    if (!(range > 0.0)) continue;
    ProjectedPrediction pp;
    pp.id = p.id;
    pp.range_m = range;
    pp.bearing_in_cam = ray / range;
    if (Camera::FieldAngle(ray) > camera.camera.MaxFieldAngle()) continue;
    // d(bearing)/d(point) = (I - b b^T) / range, so in a tangent basis E the
    // direction covariance is E^T R Sigma R^T E / range^2.
    const Eigen::Vector3d b = pp.bearing_in_cam;
    const Eigen::Vector3d helper =
        std::abs(b.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d e1 = b.cross(helper).normalized();
    const Eigen::Vector3d e2 = b.cross(e1);
    pp.tangent_basis.col(0) = e1;
    pp.tangent_basis.col(1) = e2;
    const Eigen::Matrix3d cov_cam =
        cam_from_world.rotation * p.position_covariance * cam_from_world.rotation.transpose();
    pp.tangent_covariance =
        pp.tangent_basis.transpose() * cov_cam * pp.tangent_basis / (range * range);
    // Largest eigenvalue of the symmetric 2x2 matrix, closed form.
    const Eigen::Matrix2d& c = pp.tangent_covariance;
    const double mean = 0.5 * (c(0, 0) + c(1, 1));
    const double half_diff = 0.5 * (c(0, 0) - c(1, 1));
    const double lambda_max = mean + std::sqrt(half_diff * half_diff + c(0, 1) * c(0, 1));
    pp.angular_sigma_rad = std::sqrt(std::max(0.0, lambda_max));
    Eigen::Vector2d pixel;
    if (camera.camera.Sees(ray, &pixel)) pp.pixel = pixel;
    out.push_back(pp);
  }
  return out;
}

double BearingMahalanobis2(const ProjectedPrediction& prediction,
                           const Eigen::Vector3d& observed_bearing, double bearing_sigma_rad) {
  const double c = prediction.bearing_in_cam.dot(observed_bearing);
  if (!(c > 0.0)) return std::numeric_limits<double>::infinity();
  // Gnomonic coordinates of the observation around the predicted bearing
  // (tangent of the angle along each basis vector).
  const Eigen::Vector2d r = prediction.tangent_basis.transpose() * observed_bearing / c;
  const Eigen::Matrix2d S = prediction.tangent_covariance +
                            bearing_sigma_rad * bearing_sigma_rad * Eigen::Matrix2d::Identity();
  const double det = S.determinant();
  if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
  return r.dot(S.inverse() * r);
}

}  // namespace skywatch
