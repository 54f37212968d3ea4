#include "engine/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/sim/renderer.h"

namespace skywatch::sim {

Simulator::Simulator(Scenario scenario, std::uint64_t seed)
    : scenario_(std::make_unique<Scenario>(std::move(scenario))),
      seed_(seed),
      world_(std::make_unique<World>(*scenario_, seed)) {}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::SetExternalUav(std::size_t index, PositionAt position) {
  if (index >= scenario_->uavs.size())
    throw std::invalid_argument("Simulator: no UAV " + std::to_string(index));
  external_ = External{index, std::move(position)};
}

FrameTruth Simulator::Advance() {
  const double t = FrameTime(frame_);
  world_->AdvanceTo(t);
  FrameTruth truth = world_->Truth(frame_++, t);
  if (!external_.position) return truth;
  ObjectTruth& uav = truth.uavs[external_.index];
  uav.state.position = external_.position(t);
  uav.state.velocity =
      external_.moved && t > external_.last_t
          ? Eigen::Vector3d((uav.state.position - external_.last_position) / (t - external_.last_t))
          : Eigen::Vector3d::Zero();
  external_.moved = true;
  external_.last_t = t;
  external_.last_position = uav.state.position;
  for (std::size_t c = 0; c < rig().cameras.size(); ++c)
    uav.cameras[c] = ProjectToCamera(rig().cameras[c], uav.state.position);
  return truth;
}

FrameTruth Simulator::Skip() { return Advance(); }

FrameTruth Simulator::Render(std::vector<cv::Mat>* images) {
  if (renderers_.empty()) {
    for (std::size_t i = 0; i < scenario_->rig.cameras.size(); ++i)
      renderers_.push_back(
          std::make_unique<CameraRenderer>(*scenario_, static_cast<int>(i), seed_));
  }
  FrameTruth truth = Advance();
  AirspaceState objects = world_->State();
  if (external_.position) {
    const ObjectState& flown = truth.uavs[external_.index].state;
    objects.uavs[external_.index].position = flown.position;
    objects.uavs[external_.index].velocity = flown.velocity;
  }
  images->resize(renderers_.size());
  for (std::size_t i = 0; i < renderers_.size(); ++i)
    renderers_[i]->Render(truth.t, objects, &(*images)[i]);
  return truth;
}

namespace {

// A random pixel inside camera's field of view (rejection sampling).
bool RandomPixelInView(const Camera& cam, Rng* rng, Eigen::Vector2d* px) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Eigen::Vector2d p(rng->Uniform(-0.5, cam.width() - 0.5),
                            rng->Uniform(-0.5, cam.height() - 0.5));
    const auto b = cam.CamFromImg(p);
    if (b && cam.InFieldOfView(*b)) {
      *px = p;
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<Observation2d> ObservationsForFrame(const Scenario& s, const FrameTruth& truth,
                                                Rng* rng) {
  std::vector<Observation2d> out;
  const ObservationSpec& spec = s.observations;
  for (std::size_t c = 0; c < s.rig.cameras.size(); ++c) {
    const RigCamera& rc = s.rig.cameras[c];
    const Camera& cam = rc.camera;
    const std::size_t first = out.size();
    auto add = [&](const Eigen::Vector2d& px, double size_px) {
      Observation2d o;
      o.frame = truth.frame;
      o.t = truth.t;
      o.camera = rc.id;
      o.x = px.x();
      o.y = px.y();
      o.w = o.h = std::max(1.0, std::round(size_px));
      if (cam.InImage(px)) out.push_back(o);
    };
    auto observe = [&](const ObjectTruth& obj, double span_m) {
      const CameraTruth& ct = obj.cameras[c];
      if (!ct.visible || rng->Bernoulli(spec.miss_probability)) return;
      const Eigen::Vector2d px =
          ct.pixel + spec.noise_sigma_px * Eigen::Vector2d(rng->Normal(), rng->Normal());
      const double range = (obj.state.position - rc.world_from_cam->translation).norm();
      add(px, span_m / std::max(range, 1e-3) / cam.PixelAngle());
    };
    for (std::size_t i = 0; i < truth.uavs.size(); ++i) {
      const UavSpec& u = s.uavs[i];
      if (s.mode == Mode::kNir && !u.lamp) continue;
      observe(truth.uavs[i],
              s.mode == Mode::kNir ? 2 * u.lamp->spot_radius_m : 1.54 * u.wheelbase_m);
    }
    if (spec.birds && s.mode == Mode::kVisible) {
      for (std::size_t i = 0; i < truth.birds.size(); ++i)
        observe(truth.birds[i], s.birds[i].wingspan_m);
    }
    if (spec.insects && s.mode == Mode::kVisible) {
      for (std::size_t i = 0; i < truth.insects.size(); ++i)
        if (s.insects[i].camera_index == static_cast<int>(c))
          observe(truth.insects[i], 1.4 * s.insects[i].size_m);  // the wing blur's span
    }
    if (spec.aircraft && s.mode == Mode::kVisible) {
      for (std::size_t i = 0; i < truth.aircraft.size(); ++i)
        observe(truth.aircraft[i], s.aircraft[i].wingspan_m);
    }
    for (const FalseTargetSpec& f : spec.false_targets) {
      if (f.camera != rc.id || !rng->Bernoulli(f.probability)) continue;
      add(f.position_px + f.jitter_px * Eigen::Vector2d(rng->Normal(), rng->Normal()), 3);
    }
    const int clutter = rng->Poisson(spec.clutter_per_frame);
    for (int k = 0; k < clutter; ++k) {
      Eigen::Vector2d px;
      if (RandomPixelInView(cam, rng, &px)) add(px, 1 + std::floor(3 * rng->Uniform()));
    }
    // Fisher-Yates: the order of candidates must not give the truth away.
    for (std::size_t i = out.size(); i > first + 1; --i) {
      const std::size_t j = first + rng->Next() % (i - first);
      std::swap(out[i - 1], out[j]);
    }
  }
  return out;
}

std::vector<Observation2d> GenerateObservations(const Scenario& scenario, std::uint64_t seed,
                                                std::vector<FrameTruth>* truth) {
  World world(scenario, seed);
  Rng rng(seed, 5000);
  std::vector<Observation2d> out;
  const long n = scenario.NumFrames();
  if (truth) truth->clear();
  for (long f = 0; f < n; ++f) {
    const double t = static_cast<double>(f) / scenario.frame_rate;
    world.AdvanceTo(t);
    const FrameTruth ft = world.Truth(f, t);
    auto rows = ObservationsForFrame(scenario, ft, &rng);
    out.insert(out.end(), rows.begin(), rows.end());
    if (truth) truth->push_back(ft);
  }
  return out;
}

}  // namespace skywatch::sim
