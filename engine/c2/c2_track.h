#pragma once
// What every C2 encoder takes: one confirmed track at one frame set, in the
// site frame (ENU at the rig's site origin), with its class when the tracker
// gave one. Filled from events::TrackState (live) or a tracks.csv row (export).
#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "engine/core/target_class.h"
#include "engine/core/types.h"

namespace skywatch::c2 {

struct C2Track {
  TrackId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // site frame, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // site frame, m/s
  std::optional<Eigen::Matrix3d> covariance;           // position, site frame, m^2
  std::optional<TargetClass> target_class;             // none: not classified
  double class_score = NAN;                            // probability of target_class
};

// One frame set: `t` on the rig clock (seconds, the epoch's t = 0).
struct C2Frame {
  FrameIndex frame = 0;
  double t = 0;
  std::vector<C2Track> tracks;
};

}  // namespace skywatch::c2
