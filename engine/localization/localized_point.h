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
  // How likely a chance coincidence of free candidates is in this point's
  // cameras, relative to the localiser's configured false_candidate_rate f0:
  // min(1, f_a f_b / f0^2), f_a >= f_b the two highest online false-candidate
  // rates among its views (the factor the negative-evidence test scales its
  // threshold by; docs/localization.md). 1 when not estimated. The tracker
  // scales its false-point probability by it (docs/tracking.md).
  double clutter_scale = 1.0;
  std::vector<ViewRef> views;  // size() = number of views
  int NumViews() const { return static_cast<int>(views.size()); }
};

}  // namespace skywatch
