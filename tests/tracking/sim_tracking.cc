#include "tests/tracking/sim_tracking.h"

#include <cmath>
#include <limits>

#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"
#include "engine/tracking/frame_fusion.h"

namespace skywatch::testing {
namespace {

std::vector<FrameCandidates> GroupByFrame(const sim::Scenario& scenario,
                                          const std::vector<sim::FrameTruth>& truth,
                                          const std::vector<Observation2d>& rows) {
  std::vector<FrameCandidates> frames(truth.size());
  for (std::size_t f = 0; f < truth.size(); ++f) {
    frames[f].frame = truth[f].frame;
    frames[f].time = SecondsToNs(truth[f].t);
    frames[f].pixels.assign(scenario.rig.cameras.size(), {});
  }
  for (const Observation2d& o : rows)
    frames.at(o.frame).pixels[scenario.rig.IndexOf(o.camera)].emplace_back(o.x, o.y);
  return frames;
}

double NearestDistance(const std::vector<sim::ObjectTruth>& objects, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : objects) best = std::min(best, (o.state.position - p).norm());
  return best;
}

}  // namespace

SimTrackingResult RunSimTracking(const sim::Scenario& scenario, std::uint64_t seed,
                                 const SimTrackingOptions& options) {
  std::vector<sim::FrameTruth> truth;
  const auto rows = sim::GenerateObservations(scenario, seed, &truth);
  const auto frames = GroupByFrame(scenario, truth, rows);
  FrameFusion fusion(scenario.rig,
                     FusionOptions{options.localizer, options.tracker, options.track_aided});

  SimTrackingResult result;
  std::vector<metrics::MotFrame> mot(frames.size());
  double point_sq = 0.0;
  result.min_separation_m = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto points = fusion.Localize(frames[f]);
    for (const LocalizedPoint& p : points) {
      ++result.points;
      const double to_drone = NearestDistance(truth[f].uavs, p.position_in_world);
      if (to_drone < options.threshold_m) {
        ++result.drone_points;
        point_sq += to_drone * to_drone;
      } else if (NearestDistance(truth[f].birds, p.position_in_world) >= options.threshold_m) {
        ++result.false_points;
      }
    }
    for (const TrackState& s : fusion.Track(frames[f], points))
      mot[f].hypotheses.push_back({s.id, s.position});
    for (std::size_t i = 0; i < truth[f].uavs.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        result.min_separation_m =
            std::min(result.min_separation_m,
                     (truth[f].uavs[i].state.position - truth[f].uavs[j].state.position).norm());
    for (std::size_t i = 0; i < truth[f].uavs.size(); ++i)
      mot[f].truth.push_back({static_cast<std::int64_t>(i), truth[f].uavs[i].state.position});
    for (const auto& b : truth[f].birds) mot[f].dont_care.push_back({0, b.state.position});
  }
  result.point_rmse_m =
      result.drone_points > 0 ? std::sqrt(point_sq / static_cast<double>(result.drone_points)) : 0;
  result.mot = metrics::ComputeClearMot(mot, options.threshold_m);
  result.identity = metrics::ComputeIdentityMetrics(mot, options.threshold_m);
  result.bird_reports = metrics::CountDontCareHypotheses(mot, options.threshold_m);
  return result;
}

sim::Scenario CrossingScenario(int num_drones, double angle_deg, double miss_probability,
                               double altitude_step_m, double duration_s, double speed_mps) {
  sim::Scenario s = sim::PresetScenario("crossing");
  s.name = "crossing-" + std::to_string(num_drones) + "x" + std::to_string(angle_deg);
  s.duration_s = duration_s;
  s.observations.miss_probability = miss_probability;
  const Eigen::Vector3d crossing(7.0, 7.0, 35.0);
  const double half_length = 0.5 * duration_s * speed_mps;
  const sim::UavSpec base = s.uavs.at(0);
  s.uavs.clear();
  for (int k = 0; k < num_drones; ++k) {
    const double heading = k * angle_deg * M_PI / 180.0;
    const Eigen::Vector3d dir(std::cos(heading), std::sin(heading), 0.0);
    const Eigen::Vector3d centre = crossing + Eigen::Vector3d(0, 0, altitude_step_m * k);
    sim::UavSpec u = base;
    u.id = "uav" + std::to_string(k + 1);
    u.wheelbase_m = k % 2 == 0 ? 0.65 : 0.35;
    u.max_speed_mps = std::max(u.max_speed_mps, speed_mps + 2.0);
    u.path.type = sim::PathType::kWaypoints;
    // Starts in flight at cruise speed (sim::Mover); the end lies past the
    // scenario's end so that the drones do not slow down.
    u.path.points = {centre - half_length * dir, centre + 1.5 * half_length * dir};
    u.path.speed_mps = speed_mps;
    u.path.loop = false;
    s.uavs.push_back(u);
  }
  return s;
}

sim::Scenario FormationScenario(int num_drones, double spacing_m, double miss_probability,
                                double duration_s, double speed_mps) {
  sim::Scenario s = sim::PresetScenario("crossing");
  s.name = "formation-" + std::to_string(num_drones);
  s.duration_s = duration_s;
  s.observations.miss_probability = miss_probability;
  const sim::UavSpec base = s.uavs.at(0);
  s.uavs.clear();
  const double length = duration_s * speed_mps;
  for (int k = 0; k < num_drones; ++k) {
    const Eigen::Vector3d start(7.0 + spacing_m * (k - 0.5 * (num_drones - 1)), 7.0 - 0.5 * length,
                                35.0);
    sim::UavSpec u = base;
    u.id = "uav" + std::to_string(k + 1);
    u.path.type = sim::PathType::kWaypoints;
    u.path.points = {start, start + Eigen::Vector3d(0, 1.5 * length, 0)};
    u.path.speed_mps = speed_mps;
    u.path.loop = false;
    s.uavs.push_back(u);
  }
  return s;
}

}  // namespace skywatch::testing
