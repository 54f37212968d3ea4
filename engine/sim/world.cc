#include "engine/sim/world.h"

#include <algorithm>
#include <cmath>

namespace skywatch::sim {
namespace {

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

// Time constant of the velocity loop and of the gusts (seconds), gust
// strength (m/s^2, 1 sigma).
constexpr double kVelocityTau = 0.6;
constexpr double kGustTau = 2.0;
constexpr double kGustSigma = 0.25;
constexpr double kHoverTau = 4.0;

}  // namespace

Mover::Mover(const PathSpec& path, double max_speed, double max_accel, Rng rng)
    : path_(path), max_speed_(max_speed), max_accel_(max_accel), rng_(rng) {
  const double cruise = std::min(path_.speed_mps, max_speed_);
  velocity_ = Eigen::Vector3d::Zero();
  switch (path_.type) {
    case PathType::kHover:
      position_ = path_.position;
      break;
    case PathType::kRandom: {
      for (int k = 0; k < 3; ++k)
        position_[k] = path_.center[k] + rng_.Uniform(-1, 1) * path_.half_extent[k];
      NextTarget();
      break;
    }
    case PathType::kWaypoints:
    case PathType::kLawnmower:
      position_ = path_.points.front();
      target_ = path_.points.size() > 1 ? 1 : 0;
      finished_ = path_.points.size() == 1;
      break;
  }
  // Start in flight: already at cruise speed towards the first target.
  const Eigen::Vector3d to = Target() - position_;
  if (path_.type != PathType::kHover && to.norm() > 1e-6) velocity_ = to.normalized() * cruise;
  if (velocity_.head<2>().norm() > 1e-6) yaw_ = std::atan2(velocity_.y(), velocity_.x());
}

Eigen::Vector3d Mover::Target() const {
  switch (path_.type) {
    case PathType::kHover:
      return path_.position + hover_offset_;
    case PathType::kRandom:
      return random_target_;
    default:
      return path_.points[target_];
  }
}

void Mover::NextTarget() {
  if (path_.type == PathType::kRandom) {
    for (int k = 0; k < 3; ++k)
      random_target_[k] = path_.center[k] + rng_.Uniform(-1, 1) * path_.half_extent[k];
    return;
  }
  if (path_.type == PathType::kHover) return;
  if (target_ + 1 < path_.points.size()) {
    ++target_;
  } else if (path_.loop) {
    target_ = 0;
  } else {
    finished_ = true;
  }
}

void Mover::Step(double dt) {
  const double cruise = std::min(path_.speed_mps, max_speed_);
  // Wind gusts: an Ornstein-Uhlenbeck acceleration.
  const double decay = std::exp(-dt / kGustTau);
  const double kick = kGustSigma * std::sqrt(1 - decay * decay);
  for (int k = 0; k < 3; ++k) gust_[k] = gust_[k] * decay + kick * rng_.Normal();

  Eigen::Vector3d desired = Eigen::Vector3d::Zero();
  if (path_.type == PathType::kHover) {
    const double hd = std::exp(-dt / kHoverTau);
    const double hk = path_.drift_m * std::sqrt(1 - hd * hd);
    for (int k = 0; k < 3; ++k) hover_offset_[k] = hover_offset_[k] * hd + hk * rng_.Normal();
    desired = ClampNorm((Target() - position_) / 1.5, std::min(2.0, max_speed_));
  } else {
    Eigen::Vector3d to = Target() - position_;
    const double speed = velocity_.norm();
    // Switch early enough to turn within the acceleration bound.
    const double switch_radius = std::max(1.0, 0.5 * speed * speed / max_accel_);
    if (!finished_ && to.norm() < switch_radius) {
      NextTarget();
      to = Target() - position_;
    }
    const double dist = to.norm();
    const bool stopping = finished_ || (path_.type != PathType::kRandom && !path_.loop &&
                                        target_ + 1 == path_.points.size());
    double v = cruise;
    if (stopping) v = std::min(v, std::sqrt(2.0 * 0.7 * max_accel_ * dist));
    if (dist > 1e-6) desired = to * (v / dist);
  }
  const Eigen::Vector3d accel = ClampNorm((desired - velocity_) / kVelocityTau, max_accel_) + gust_;
  velocity_ = ClampNorm(velocity_ + accel * dt, max_speed_);
  position_ += velocity_ * dt;
  if (velocity_.head<2>().norm() > 0.5) yaw_ = std::atan2(velocity_.y(), velocity_.x());
}

CameraTruth ProjectToCamera(const RigCamera& camera, const Eigen::Vector3d& point_in_world) {
  CameraTruth c;
  const Eigen::Vector3d ray = camera.world_from_cam->Inverse() * point_in_world;
  const auto px = camera.camera.ImgFromCam(ray);
  if (px) {
    c.projects = true;
    c.pixel = *px;
    c.visible = camera.camera.InFieldOfView(ray) && camera.camera.InImage(*px);
  }
  return c;
}

World::World(const Scenario& scenario, std::uint64_t seed) : scenario_(&scenario) {
  // A fixed internal step (<= 10 ms, an integer fraction of the frame).
  const int sub = std::max(1, static_cast<int>(std::ceil(100.0 / scenario.frame_rate - 1e-9)));
  dt_ = 1.0 / (scenario.frame_rate * sub);
  std::uint64_t stream = 1000;
  for (const UavSpec& u : scenario.uavs)
    uavs_.emplace_back(u.path, u.max_speed_mps, u.max_accel_mps2, Rng(seed, stream++));
  stream = 2000;
  for (const BirdSpec& b : scenario.birds)
    birds_.emplace_back(b.path, b.max_speed_mps, b.max_accel_mps2, Rng(seed, stream++));
}

void World::AdvanceTo(double t) {
  while (time_ + 0.5 * dt_ < t) {
    for (Mover& m : uavs_) m.Step(dt_);
    for (Mover& m : birds_) m.Step(dt_);
    time_ += dt_;
  }
}

std::vector<ObjectState> World::Uavs() const {
  std::vector<ObjectState> out;
  for (std::size_t i = 0; i < uavs_.size(); ++i)
    out.push_back(
        {scenario_->uavs[i].id, uavs_[i].position(), uavs_[i].velocity(), uavs_[i].yaw()});
  return out;
}

std::vector<ObjectState> World::Birds() const {
  std::vector<ObjectState> out;
  for (std::size_t i = 0; i < birds_.size(); ++i)
    out.push_back(
        {scenario_->birds[i].id, birds_[i].position(), birds_[i].velocity(), birds_[i].yaw()});
  return out;
}

FrameTruth World::Truth(FrameIndex frame, double t) const {
  FrameTruth truth;
  truth.frame = frame;
  truth.t = t;
  auto project = [&](const std::vector<ObjectState>& states, std::vector<ObjectTruth>* out) {
    for (const ObjectState& s : states) {
      ObjectTruth o;
      o.state = s;
      for (const RigCamera& c : scenario_->rig.cameras)
        o.cameras.push_back(ProjectToCamera(c, s.position));
      out->push_back(std::move(o));
    }
  };
  project(Uavs(), &truth.uavs);
  project(Birds(), &truth.birds);
  return truth;
}

}  // namespace skywatch::sim
