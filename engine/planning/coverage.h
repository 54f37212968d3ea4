#pragma once
// What a camera layout sees at one point and how well (docs/planning.md):
// the cameras that see the point (in front, inside the lens' field of view
// and inside the image, Camera::Sees), and the Cramer-Rao bound of its 3D
// position from those views under isotropic pixel noise sigma:
//
//   F = sum over views of J^T J / sigma^2,  J = d pixel / d point (2x3),
//   bound = F^-1 (m^2); RMS = sqrt(trace), worst axis = sqrt(max eigenvalue).
//
// J is the camera model's own Jacobian (Camera::ImgFromCam with Jacobian)
// chained with the pose, the same linearisation the localiser's refinement
// and covariance use (engine/geometry/triangulation.h), so the bound is the
// covariance the localiser reports for a point seen by those cameras.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "engine/camera/rig.h"

namespace skywatch::planning {

// One camera of a layout: intrinsics and pose (not owned by the rig: the
// planner adds hypothetical cameras).
struct PlannedCamera {
  Camera camera;
  Rigid3d world_from_cam;
  Rigid3d cam_from_world;  // world_from_cam.Inverse()
};

// The posed cameras of a rig; throws InputError naming the first camera
// without a pose.
std::vector<PlannedCamera> PlannedCameras(const Rig& rig);
PlannedCamera MakePlannedCamera(const Camera& camera, const Rigid3d& world_from_cam);

// One camera's view of a point: its pixel and d pixel / d point.
struct PointView {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 3> jacobian = Eigen::Matrix<double, 2, 3>::Zero();
};
// nullopt when the camera does not see the point.
std::optional<PointView> ViewOf(const PlannedCamera& camera, const Eigen::Vector3d& point_in_world);

// The Cramer-Rao bound of a Fisher information matrix (m^-2).
struct PositionBound {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2
  double rms_m = 0.0;                                    // sqrt(trace)
  double worst_axis_m = 0.0;                             // sqrt(max eigenvalue)
};
// nullopt when the information is singular (fewer than two views, or views
// along one line): the position is not observable.
std::optional<PositionBound> BoundFromInformation(const Eigen::Matrix3d& information);

// J^T J / sigma^2 of one view.
Eigen::Matrix3d ViewInformation(const PointView& view, double pixel_sigma_px);

struct PointCoverage {
  int views = 0;             // cameras that see the point
  std::vector<int> cameras;  // their indices
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  std::optional<PositionBound> bound;  // nullopt: blind (< 2 views or singular)
};

PointCoverage CoverageAt(const std::vector<PlannedCamera>& cameras,
                         const Eigen::Vector3d& point_in_world, double pixel_sigma_px);

}  // namespace skywatch::planning
