#pragma once
// Rigid and similarity transforms with the frames in the name:
// `world_from_cam * point_in_cam = point_in_world`.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skywatch {

struct Rigid3d {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Rigid3d operator*(const Rigid3d& o) const {
    return {rotation * o.rotation, rotation * o.translation + translation};
  }
  Rigid3d Inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }
};

// world = scale * R * x + t
struct Sim3d {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const {
    return scale * (rotation * p) + translation;
  }
};

// Angle of the relative rotation a^T b, radians.
inline double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace skywatch
