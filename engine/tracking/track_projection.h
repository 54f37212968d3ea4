#pragma once
// Track-aided association: the tracker's predictions seen from one camera,
// as unit bearings with an angular uncertainty (and the pixel where the
// camera sees them). The localisation stage can use these to decide which
// candidates of different cameras belong to the same UAV in crowded frames:
// a candidate whose bearing is inside a prediction's angular gate in two or
// more cameras is a strong hint that those candidates form one target.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/tracking/tracker.h"

namespace skywatch {

struct ProjectedPrediction {
  TrackId id = -1;
  Eigen::Vector3d bearing_in_cam = Eigen::Vector3d::UnitZ();  // unit
  // Covariance (rad^2) of the bearing's direction in the tangent plane,
  // basis `tangent_basis` (3x2, orthonormal, perpendicular to the bearing).
  Eigen::Matrix2d tangent_covariance = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 3, 2> tangent_basis = Eigen::Matrix<double, 3, 2>::Zero();
  double angular_sigma_rad = 0.0;        // sqrt of the largest eigenvalue
  double range_m = 0.0;                  // distance from the camera centre
  std::optional<Eigen::Vector2d> pixel;  // set if the camera sees it
};

// Predictions in front of the camera (any field angle the model covers);
// a camera without a pose gives an empty result.
std::vector<ProjectedPrediction> ProjectPredictions(
    const RigCamera& camera, const std::vector<TrackPrediction>& predictions);

// Squared Mahalanobis distance (chi-square, 2 dof) between an observed unit
// bearing (camera frame) and a projected prediction, the observation having
// an isotropic angular sigma. +inf if the bearing points away (> 90 deg).
double BearingMahalanobis2(const ProjectedPrediction& prediction,
                           const Eigen::Vector3d& observed_bearing, double bearing_sigma_rad);

}  // namespace skywatch
