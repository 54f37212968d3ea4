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
constexpr double kOrbitTau = 1.0;   // radial and height corrections on an orbit
constexpr double kWanderTau = 3.0;  // flock members' drift about their place

// Horizontal unit vector of the tangent of an orbit at `radial`.
Eigen::Vector3d OrbitTangent(const Eigen::Vector3d& radial, bool clockwise) {
  return clockwise ? Eigen::Vector3d(radial.y(), -radial.x(), 0)
                   : Eigen::Vector3d(-radial.y(), radial.x(), 0);
}

// Horizontal unit vector from an orbit's centre to p (east when at it).
Eigen::Vector3d OrbitRadial(const Eigen::Vector3d& p, const Eigen::Vector3d& centre) {
  Eigen::Vector3d r = p - centre;
  r.z() = 0;
  return r.norm() > 1e-9 ? Eigen::Vector3d(r.normalized()) : Eigen::Vector3d::UnitX();
}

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
    case PathType::kOrbit: {
      const double a = path_.start_deg * M_PI / 180;
      const Eigen::Vector3d radial(std::sin(a), std::cos(a), 0);
      position_ = path_.center + path_.radius_m * radial;
      velocity_ = OrbitTangent(radial, path_.clockwise) * cruise;
      yaw_ = std::atan2(velocity_.y(), velocity_.x());
      return;
    }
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
    case PathType::kOrbit:
      return path_.center;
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
  } else if (path_.type == PathType::kOrbit) {
    // Along the circle, pulled back onto it and to its height.
    const Eigen::Vector3d radial = OrbitRadial(position_, path_.center);
    Eigen::Vector3d rel = position_ - path_.center;
    rel.z() = 0;
    // Feed-forward of the centripetal acceleration v^2 / r through the
    // velocity loop, so that the bird holds the radius instead of settling
    // outside it.
    const double inward = cruise * cruise / path_.radius_m * kVelocityTau;
    desired = OrbitTangent(radial, path_.clockwise) * cruise +
              radial * ((path_.radius_m - rel.norm()) / kOrbitTau - inward) +
              Eigen::Vector3d::UnitZ() * ((path_.center.z() - position_.z()) / kOrbitTau);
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

InsectMover::InsectMover(const InsectSpec& spec, const Rigid3d& world_from_cam, Rng rng)
    : spec_(spec), world_from_cam_(world_from_cam), rng_(rng) {
  // Start somewhere inside the region, flying in a random direction.
  const double cone = spec_.cone_deg * M_PI / 180;
  const double a = rng_.Uniform(0, 2 * M_PI), b = cone * std::sqrt(rng_.Uniform());
  const double d = rng_.Uniform(spec_.min_distance_m, spec_.max_distance_m);
  position_ =
      d * Eigen::Vector3d(std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), std::cos(b));
  for (int k = 0; k < 3; ++k) velocity_[k] = spec_.speed_mps / std::sqrt(3.0) * rng_.Normal();
}

bool InsectMover::Inside(const Eigen::Vector3d& p) const {
  const double d = p.norm();
  return d >= spec_.min_distance_m && d <= spec_.max_distance_m &&
         p.z() >= d * std::cos(spec_.cone_deg * M_PI / 180);
}

void InsectMover::Step(double dt) {
  const double decay = std::exp(-dt / spec_.turn_s);
  const double kick = spec_.speed_mps / std::sqrt(3.0) * std::sqrt(1 - decay * decay);
  for (int k = 0; k < 3; ++k) velocity_[k] = velocity_[k] * decay + kick * rng_.Normal();
  if (!Inside(position_)) {
    // Dart back towards the middle of the region.
    const Eigen::Vector3d middle =
        Eigen::Vector3d::UnitZ() * (0.5 * (spec_.min_distance_m + spec_.max_distance_m));
    const Eigen::Vector3d back = (middle - position_).normalized() * spec_.speed_mps;
    velocity_ += (back - velocity_) * std::min(1.0, dt / (0.3 * spec_.turn_s));
  }
  position_ += velocity_ * dt;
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
  stream = 7000;
  for (std::size_t i = 0; i < scenario.birds.size(); ++i)
    wander_.push_back({Eigen::Vector3d::Zero(), Rng(seed, stream++)});
  stream = 6000;
  for (const InsectSpec& in : scenario.insects)
    insects_.emplace_back(in, *scenario.rig.cameras[in.camera_index].world_from_cam,
                          Rng(seed, stream++));
}

void World::AdvanceTo(double t) {
  const double decay = std::exp(-dt_ / kWanderTau);
  while (time_ + 0.5 * dt_ < t) {
    for (Mover& m : uavs_) m.Step(dt_);
    for (std::size_t i = 0; i < birds_.size(); ++i) {
      const BirdSpec& b = scenario_->birds[i];
      if (b.follows < 0) birds_[i].Step(dt_);
      if (b.wander_m <= 0) continue;
      Wander& w = wander_[i];
      const double kick = b.wander_m * std::sqrt(1 - decay * decay);
      for (int k = 0; k < 3; ++k) w.offset[k] = w.offset[k] * decay + kick * w.rng.Normal();
    }
    for (InsectMover& m : insects_) m.Step(dt_);
    time_ += dt_;
  }
}

ObjectState World::BirdState(std::size_t i) const {
  const BirdSpec& b = scenario_->birds[i];
  if (b.follows < 0) {
    const Mover& m = birds_[i];
    if (b.wander_m <= 0) return {b.id, m.position(), m.velocity(), m.yaw()};
    return {b.id, m.position() + wander_[i].offset, m.velocity(), m.yaw()};
  }
  // A flock member keeps its place in the leader's frame.
  const Mover& lead = birds_[b.follows];
  const double yaw = lead.yaw();
  const Eigen::Vector3d fwd(std::cos(yaw), std::sin(yaw), 0), left(-fwd.y(), fwd.x(), 0);
  const Eigen::Vector3d& f = b.formation_m;
  const Eigen::Vector3d p =
      lead.position() + fwd * f.x() + left * f.y() + Eigen::Vector3d::UnitZ() * f.z();
  return {b.id, p + wander_[i].offset, lead.velocity(), yaw};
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
  for (std::size_t i = 0; i < birds_.size(); ++i) out.push_back(BirdState(i));
  return out;
}

std::vector<ObjectState> World::Insects() const {
  std::vector<ObjectState> out;
  for (std::size_t i = 0; i < insects_.size(); ++i) {
    const Eigen::Vector3d v = insects_[i].velocity();
    out.push_back({scenario_->insects[i].id, insects_[i].position(), v, std::atan2(v.y(), v.x())});
  }
  return out;
}

std::vector<ObjectState> World::Aircraft() const {
  std::vector<ObjectState> out;
  for (const AircraftSpec& a : scenario_->aircraft) {
    const double h = a.heading_deg * M_PI / 180;
    const Eigen::Vector3d v(a.speed_mps * std::sin(h), a.speed_mps * std::cos(h), a.climb_mps);
    out.push_back({a.id, a.position + v * time_, v, std::atan2(v.y(), v.x())});
  }
  return out;
}

AirspaceState World::State() const { return {Uavs(), Birds(), Insects(), Aircraft()}; }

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
  project(Insects(), &truth.insects);
  project(Aircraft(), &truth.aircraft);
  return truth;
}

}  // namespace skywatch::sim
