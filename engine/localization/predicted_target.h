#pragma once
// What the localiser may be told about where targets are expected this frame
// set (track-aided association): e.g. confirmed tracks predicted to the
// frame time. Plain value type, so that localisation does not depend on
// tracking.
#include <Eigen/Core>

namespace skywatch {

struct PredictedTarget {
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // m^2, world frame
};

}  // namespace skywatch
