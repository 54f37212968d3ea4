#include "engine/planning/coverage.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "engine/core/error.h"

namespace skywatch::planning {

std::vector<PlannedCamera> PlannedCameras(const Rig& rig) {
  std::vector<PlannedCamera> out;
  out.reserve(rig.cameras.size());
  for (const RigCamera& c : rig.cameras) {
    if (!c.world_from_cam)
      throw InputError("camera " + c.id + " has no pose (the planner needs every camera posed)");
    out.push_back(MakePlannedCamera(c.camera, *c.world_from_cam));
  }
  return out;
}

PlannedCamera MakePlannedCamera(const Camera& camera, const Rigid3d& world_from_cam) {
  return {camera, world_from_cam, world_from_cam.Inverse()};
}

std::optional<PointView> ViewOf(const PlannedCamera& c, const Eigen::Vector3d& point_in_world) {
  const Eigen::Vector3d ray = c.cam_from_world * point_in_world;
  // The cheap test first: most of a wide grid is outside some camera's field.
  if (!(ray.squaredNorm() > 0) || !c.camera.InFieldOfView(ray)) return std::nullopt;
  Eigen::Matrix<double, 2, 3> d_pixel_d_ray;
  const auto pixel = c.camera.ImgFromCam(ray, &d_pixel_d_ray);
  if (!pixel || !pixel->allFinite() || !c.camera.InImage(*pixel)) return std::nullopt;
  PointView view;
  view.pixel = *pixel;
  view.jacobian = d_pixel_d_ray * c.cam_from_world.rotation;
  return view;
}

Eigen::Matrix3d ViewInformation(const PointView& view, double pixel_sigma_px) {
  return view.jacobian.transpose() * view.jacobian / (pixel_sigma_px * pixel_sigma_px);
}

std::optional<PositionBound> BoundFromInformation(const Eigen::Matrix3d& information) {
  if (!information.allFinite()) return std::nullopt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(information);
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  // One view gives rank 2 (nothing along its ray); rays nearly along one
  // line leave the depth unobservable too. 1e-10 of the largest eigenvalue
  // is a ratio of 1e5 between the best and worst axis' standard deviation.
  if (!(lambda(0) > 1e-10 * lambda(2))) return std::nullopt;
  PositionBound bound;
  const Eigen::Vector3d variances = lambda.cwiseInverse();
  bound.covariance = eig.eigenvectors() * variances.asDiagonal() * eig.eigenvectors().transpose();
  bound.rms_m = std::sqrt(variances.sum());
  bound.worst_axis_m = std::sqrt(variances(0));
  return bound;
}

PointCoverage CoverageAt(const std::vector<PlannedCamera>& cameras,
                         const Eigen::Vector3d& point_in_world, double pixel_sigma_px) {
  PointCoverage out;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const auto view = ViewOf(cameras[i], point_in_world);
    if (!view) continue;
    ++out.views;
    out.cameras.push_back(static_cast<int>(i));
    out.information += ViewInformation(*view, pixel_sigma_px);
  }
  if (out.views >= 2) out.bound = BoundFromInformation(out.information);
  return out;
}

}  // namespace skywatch::planning
