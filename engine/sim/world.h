#pragma once
// The moving airspace: UAVs and birds as point masses that follow their
// paths with bounded speed and acceleration, stepped on a fixed internal
// clock so that rendering and observation modes see the same trajectories
// for a given seed. Also the ground-truth projection into every camera.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/core/types.h"
#include "engine/sim/rng.h"
#include "engine/sim/scenario.h"

namespace skywatch::sim {

// Follows a PathSpec: steers towards the current target with the cruise
// speed, slows down for a final stop, turns within the acceleration bound,
// plus a small wind-gust acceleration.
class Mover {
 public:
  Mover(const PathSpec& path, double max_speed, double max_accel, Rng rng);
  void Step(double dt);
  const Eigen::Vector3d& position() const { return position_; }
  const Eigen::Vector3d& velocity() const { return velocity_; }
  // Heading (radians, atan2(vy, vx)), held while hovering.
  double yaw() const { return yaw_; }

 private:
  Eigen::Vector3d Target() const;
  void NextTarget();

  PathSpec path_;
  double max_speed_, max_accel_;
  Rng rng_;
  Eigen::Vector3d position_, velocity_;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hover_offset_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d random_target_ = Eigen::Vector3d::Zero();
  std::size_t target_ = 0;
  bool finished_ = false;
  double yaw_ = 0;
};

// One object's state at a frame.
struct ObjectState {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0;
};

// Where an object appears in one camera.
struct CameraTruth {
  bool projects = false;  // the model has a projection for the ray
  bool visible = false;   // in the field of view and inside the image
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

struct ObjectTruth {
  ObjectState state;
  std::vector<CameraTruth> cameras;  // rig order
};

struct FrameTruth {
  FrameIndex frame = 0;
  double t = 0;
  std::vector<ObjectTruth> uavs;   // scenario order (these go to gt.csv)
  std::vector<ObjectTruth> birds;  // distractors, not in gt.csv
};

CameraTruth ProjectToCamera(const RigCamera& camera, const Eigen::Vector3d& point_in_world);

class World {
 public:
  World(const Scenario& scenario, std::uint64_t seed);
  // Advances to time t (seconds, non-decreasing) on the internal clock.
  void AdvanceTo(double t);
  std::vector<ObjectState> Uavs() const;
  std::vector<ObjectState> Birds() const;
  // Ground truth (states and per-camera projections) at the current time.
  FrameTruth Truth(FrameIndex frame, double t) const;

 private:
  const Scenario* scenario_;
  std::vector<Mover> uavs_, birds_;
  double time_ = 0;
  double dt_ = 0.01;
};

}  // namespace skywatch::sim
