#pragma once
// What 3D localisation hands to tracking: one triangulated target in one
// frame set, with its uncertainty. Plain value type (no behaviour).
#include <Eigen/Core>
#include <vector>

#include "engine/core/types.h"

namespace skywatch {

// Which candidate of which camera a point was built from.
struct ViewRef {
  int camera_index = -1;     // index into Rig::cameras
  int candidate_index = -1;  // index into that camera's candidates this frame
};

struct LocalizedPoint {
  FrameIndex frame = 0;
  TimeNs time = 0;
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // m^2, world frame
  double reproj_rms_px = 0.0;
  std::vector<ViewRef> views;  // size() = number of views
  int NumViews() const { return static_cast<int>(views.size()); }
};

}  // namespace skywatch
