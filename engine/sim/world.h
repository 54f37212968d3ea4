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

// An insect near one lens: an Ornstein-Uhlenbeck velocity (RMS speed_mps,
// time constant turn_s) in that camera's frame, steered back when it leaves
// the region between min and max distance inside the cone about the axis.
class InsectMover {
 public:
  InsectMover(const InsectSpec& spec, const Rigid3d& world_from_cam, Rng rng);
  void Step(double dt);
  Eigen::Vector3d position() const { return world_from_cam_ * position_; }
  Eigen::Vector3d velocity() const { return world_from_cam_.rotation * velocity_; }

 private:
  bool Inside(const Eigen::Vector3d& p) const;

  InsectSpec spec_;
  Rigid3d world_from_cam_;
  Rng rng_;
  Eigen::Vector3d position_, velocity_;  // camera frame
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
  std::vector<ObjectTruth> uavs;  // scenario order (these go to gt.csv)
  // Distractors (gt_distractors.csv, not gt.csv), scenario order. An
  // insect's `cameras` are geometric; only its own camera draws it.
  std::vector<ObjectTruth> birds;
  std::vector<ObjectTruth> insects;
  std::vector<ObjectTruth> aircraft;
};

// Every moving object's state at one time: what a renderer draws.
struct AirspaceState {
  std::vector<ObjectState> uavs, birds, insects, aircraft;
};

CameraTruth ProjectToCamera(const RigCamera& camera, const Eigen::Vector3d& point_in_world);

class World {
 public:
  World(const Scenario& scenario, std::uint64_t seed);
  // Advances to time t (seconds, non-decreasing) on the internal clock.
  void AdvanceTo(double t);
  std::vector<ObjectState> Uavs() const;
  std::vector<ObjectState> Birds() const;
  std::vector<ObjectState> Insects() const;
  std::vector<ObjectState> Aircraft() const;
  AirspaceState State() const;
  // Ground truth (states and per-camera projections) at the current time.
  FrameTruth Truth(FrameIndex frame, double t) const;

 private:
  const Scenario* scenario_;
  // Slow drift of a flock member about its place (zero for other birds).
  struct Wander {
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    Rng rng;
  };
  ObjectState BirdState(std::size_t i) const;

  std::vector<Mover> uavs_, birds_;  // a flock member's mover is not stepped
  std::vector<Wander> wander_;       // per bird
  std::vector<InsectMover> insects_;
  double time_ = 0;
  double dt_ = 0.01;
};

}  // namespace skywatch::sim
