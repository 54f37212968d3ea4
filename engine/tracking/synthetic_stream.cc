#include "engine/tracking/synthetic_stream.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace skywatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d Horizontal(double heading_rad) {
  return {std::cos(heading_rad), std::sin(heading_rad), 0.0};
}

bool InBlackout(const SyntheticTarget& target, double t) {
  for (const auto& [from, to] : target.blackouts)
    if (t >= from && t < to) return true;
  return false;
}

}  // namespace

Eigen::Vector3d SyntheticTrajectory::PositionAt(double t_s) const {
  const double dt = t_s - t_ref_s;
  return origin + velocity * dt +
         weave_amplitude_m * std::sin(2.0 * kPi * dt / weave_period_s) * weave_axis;
}

Eigen::Matrix3d SyntheticPointCovariance(const SyntheticStreamOptions& o,
                                         const Eigen::Vector3d& position) {
  const Eigen::Vector3d ray = position - o.observer;
  const double range = std::max(ray.norm(), 1.0);
  const Eigen::Vector3d u = ray / range;
  const double lateral = o.angular_sigma_rad * range;
  const double along = std::max(lateral, o.range_sigma_per_m2 * range * range);
  return along * along * (u * u.transpose()) +
         lateral * lateral * (Eigen::Matrix3d::Identity() - u * u.transpose());
}

std::vector<SyntheticFrame> GenerateStream(const std::vector<SyntheticTarget>& targets,
                                           const SyntheticStreamOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::poisson_distribution<int> clutter(o.clutter_per_frame);
  std::poisson_distribution<int> near_clutter(o.near_clutter_per_frame);

  auto noisy_point = [&](FrameIndex f, TimeNs time, const Eigen::Vector3d& p) {
    LocalizedPoint lp;
    lp.frame = f;
    lp.time = time;
    lp.covariance = SyntheticPointCovariance(o, p);
    const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(lp.covariance).matrixL();
    lp.position_in_world = p + L * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    lp.reproj_rms_px = 0.5;
    lp.views = {ViewRef{0, 0}, ViewRef{1, 0}};
    return lp;
  };

  const int num_frames = static_cast<int>(std::floor(o.duration_s * o.fps));
  std::vector<SyntheticFrame> frames(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    SyntheticFrame& frame = frames[f];
    const double t = f / o.fps;
    frame.frame = f;
    frame.time = SecondsToNs(t);
    // Detected true positions this frame (before merging).
    struct Detected {
      std::int64_t id;
      SyntheticKind kind;
      Eigen::Vector3d p;
    };
    std::vector<Detected> detected;
    std::vector<Eigen::Vector3d> drones_now;
    for (const auto& target : targets) {
      if (t < target.start_s || t > target.end_s) continue;
      const Eigen::Vector3d p = target.trajectory.PositionAt(t);
      if (target.kind == SyntheticKind::kDrone) {
        frame.truth.push_back({target.id, p});
        drones_now.push_back(p);
      }
      const bool missed = uniform(rng) < o.miss_probability;
      if (!missed && !InBlackout(target, t)) detected.push_back({target.id, target.kind, p});
    }
    // Close drones are not separated by the localisation: one point.
    std::vector<char> merged(detected.size(), 0);
    for (size_t a = 0; a < detected.size(); ++a) {
      if (merged[a]) continue;
      Eigen::Vector3d p = detected[a].p;
      std::int64_t source = detected[a].id;
      for (size_t b = a + 1; b < detected.size(); ++b) {
        if (merged[b] || detected[a].kind != SyntheticKind::kDrone ||
            detected[b].kind != SyntheticKind::kDrone)
          continue;
        if ((detected[a].p - detected[b].p).norm() < o.merge_distance_m) {
          merged[b] = 1;
          p = 0.5 * (detected[a].p + detected[b].p);
          source = -2;
        }
      }
      frame.points.push_back(noisy_point(f, frame.time, p));
      frame.point_source.push_back(source);
    }
    const int n_clutter = clutter(rng);
    for (int k = 0; k < n_clutter; ++k) {
      Eigen::Vector3d p;
      for (int i = 0; i < 3; ++i)
        p[i] = o.clutter_min[i] + uniform(rng) * (o.clutter_max[i] - o.clutter_min[i]);
      frame.points.push_back(noisy_point(f, frame.time, p));
      frame.point_source.push_back(-1);
    }
    if (!drones_now.empty()) {
      const int n_near = near_clutter(rng);
      for (int k = 0; k < n_near; ++k) {
        const auto& centre = drones_now[std::min<size_t>(
            drones_now.size() - 1, static_cast<size_t>(uniform(rng) * drones_now.size()))];
        Eigen::Vector3d offset;
        do {
          offset =
              Eigen::Vector3d(2 * uniform(rng) - 1, 2 * uniform(rng) - 1, 2 * uniform(rng) - 1);
        } while (offset.squaredNorm() > 1.0);
        frame.points.push_back(
            noisy_point(f, frame.time, centre + o.near_clutter_radius_m * offset));
        frame.point_source.push_back(-1);
      }
    }
    // The localisation's output order carries no identity.
    std::vector<int> order(frame.points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<LocalizedPoint> points;
    std::vector<std::int64_t> sources;
    for (int i : order) {
      points.push_back(frame.points[i]);
      sources.push_back(frame.point_source[i]);
    }
    frame.points.swap(points);
    frame.point_source.swap(sources);
  }
  return frames;
}

std::vector<SyntheticTarget> CrossingScenario(double angle_deg, double duration_s, double speed_mps,
                                              double separation_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double heading = 2.0 * kPi * uniform(rng);
  const Eigen::Vector3d centre(0.0, 70.0, 25.0);
  const double t_cross = 0.5 * duration_s;
  std::vector<SyntheticTarget> out;
  for (int k = 0; k < 2; ++k) {
    SyntheticTarget t;
    t.id = k + 1;
    const Eigen::Vector3d dir = Horizontal(heading + k * angle_deg * kPi / 180.0);
    t.trajectory.origin = centre + Eigen::Vector3d(0, 0, (k - 0.5) * separation_m);
    t.trajectory.velocity = speed_mps * dir;
    t.trajectory.t_ref_s = t_cross;
    // Weave sideways for one, up and down for the other; zero at the crossing.
    t.trajectory.weave_axis =
        k == 0 ? Eigen::Vector3d(-dir.y(), dir.x(), 0.0) : Eigen::Vector3d::UnitZ();
    t.trajectory.weave_amplitude_m = 1.0 + 2.0 * uniform(rng);
    t.trajectory.weave_period_s = 6.0 + 6.0 * uniform(rng);
    t.start_s = 0.0;
    t.end_s = duration_s;
    out.push_back(t);
  }
  return out;
}

std::vector<SyntheticTarget> SwarmScenario(int num_drones, double duration_s, double speed_mps,
                                           double stagger_s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double heading = 2.0 * kPi * uniform(rng);
  const Eigen::Vector3d centre(0.0, 70.0, 25.0);
  const double spread_deg = num_drones > 1 ? 150.0 / (num_drones - 1) : 0.0;
  const double t0 = 0.5 * duration_s - 0.5 * stagger_s * (num_drones - 1);
  std::vector<SyntheticTarget> out;
  for (int k = 0; k < num_drones; ++k) {
    SyntheticTarget t;
    t.id = k + 1;
    const Eigen::Vector3d dir = Horizontal(heading + k * spread_deg * kPi / 180.0);
    t.trajectory.origin = centre + Eigen::Vector3d(0, 0, 3.0 * (uniform(rng) - 0.5));
    t.trajectory.velocity = speed_mps * (0.8 + 0.4 * uniform(rng)) * dir;
    t.trajectory.t_ref_s = t0 + k * stagger_s;
    t.trajectory.weave_axis =
        (k % 2 == 0) ? Eigen::Vector3d(-dir.y(), dir.x(), 0.0) : Eigen::Vector3d::UnitZ();
    t.trajectory.weave_amplitude_m = 1.0 + 2.0 * uniform(rng);
    t.trajectory.weave_period_s = 6.0 + 6.0 * uniform(rng);
    t.start_s = 0.0;
    t.end_s = duration_s;
    out.push_back(t);
  }
  return out;
}

void AddBirdAndGhost(double t_s, double seen_s, std::uint64_t seed,
                     std::vector<SyntheticTarget>* targets) {
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  SyntheticTarget bird;
  bird.id = 900;
  bird.kind = SyntheticKind::kBird;
  bird.trajectory.origin = Eigen::Vector3d(-30.0 + 60.0 * uniform(rng), 50.0 + 40.0 * uniform(rng),
                                           10.0 + 30.0 * uniform(rng));
  bird.trajectory.velocity = 10.0 * Horizontal(2.0 * kPi * uniform(rng));
  bird.trajectory.t_ref_s = t_s;
  bird.start_s = t_s;
  bird.end_s = t_s + seen_s;
  targets->push_back(bird);

  SyntheticTarget ghost;
  ghost.id = 901;
  ghost.kind = SyntheticKind::kGhost;
  ghost.trajectory.origin = Eigen::Vector3d(-20.0 + 40.0 * uniform(rng), 60.0 + 20.0 * uniform(rng),
                                            5.0 + 10.0 * uniform(rng));
  targets->push_back(ghost);
}

}  // namespace skywatch
