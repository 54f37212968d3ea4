#include "tests/scaleout/two_arrays.h"

#include <Eigen/Core>
#include <iostream>
#include <utility>

#include "engine/sim/simulator.h"
#include "tests/scaleout/simulated_edges.h"

namespace skywatch::scaleout::testing {

std::string TwoArraysJson(double b_x) {
  std::vector<LensMount> cameras;
  for (const double centre : {0.0, b_x}) {
    const double out = centre == 0.0 ? 270 : 90;  // A looks west, B east
    for (const auto& [dx, dy] : {std::pair{-5, -5}, {5, -5}, {-5, 5}, {5, 5}})
      cameras.push_back({Eigen::Vector3d(centre + dx, dy, 0), 45, out});
  }
  const double end_x = b_x + 40;
  return DemoLensSiteJson(cameras, 15,
                          R"({"duration_s": )" + std::to_string((end_x + 40) / 10 + 1) + R"(,
           "uavs": [{"id": "uav1", "wheelbase_mm": 650, "colour": [35, 35, 40],
                     "path": {"type": "waypoints", "points": [[-40, 0, 40], [)" +
                              std::to_string(end_x) +
                              R"(, 0, 40]], "speed_mps": 10, "loop": false}}],
           "birds": [],
           "observations": {"noise_sigma_px": 0.3, "miss_probability": 0.02,
                            "clutter_per_frame": 0}})");
}

sim::Scenario TwoArrays(double b_x) {
  return sim::ScenarioFromJson(TwoArraysJson(b_x), "two arrays");
}

Crossing ScoreCrossing(const sim::Scenario& scenario,
                       const std::map<std::int64_t, std::vector<events::TrackState>>& tracks,
                       std::int64_t frames) {
  Crossing out;
  // The geometry: who sees the UAV, frame by frame (its candidates).
  const auto messages = SimulatedMessages(scenario, SimulatedNodes(scenario, 2), frames, 0);
  std::vector<char> seen_by(static_cast<std::size_t>(frames));
  for (std::int64_t k = 0; k < frames; ++k) {
    int a = 0, b = 0;
    for (std::size_t c = 0; c < messages[static_cast<std::size_t>(k)].size(); ++c)
      (c < 4 ? a : b) += !messages[static_cast<std::size_t>(k)][c].candidates.empty();
    seen_by[static_cast<std::size_t>(k)] = a >= 2 && b >= 2 ? '2'
                                           : a >= 2         ? 'A'
                                           : b >= 2         ? 'B'
                                                            : '-';
    ++out.seen[seen_by[static_cast<std::size_t>(k)]];
  }
  sim::Simulator truth(scenario, 1);
  for (std::int64_t k = 0; k < frames; ++k) {
    const Eigen::Vector3d uav = truth.Skip().uavs.at(0).state.position;
    if (k < 10) continue;  // the track's confirmation
    ++out.scored;
    const auto it = tracks.find(k);
    if (it == tracks.end()) continue;
    bool found = false;
    for (const auto& t : it->second) {
      const double d = (Eigen::Vector3d(t.position[0], t.position[1], t.position[2]) - uav).norm();
      if (d < 3.0 && !found) {
        found = true;
        out.ids.insert(t.id);
        ++out.matched[seen_by[static_cast<std::size_t>(k)]];
      } else {
        ++out.extra;
      }
    }
  }
  std::cerr << "frames seen by A alone " << out.seen['A'] << ", both " << out.seen['2']
            << ", B alone " << out.seen['B'] << ", neither " << out.seen['-']
            << "; tracked within 3 m: " << out.matched['A'] << ", " << out.matched['2'] << ", "
            << out.matched['B'] << ", " << out.matched['-'] << "; ids " << out.ids.size()
            << ", other tracks " << out.extra << " over " << out.scored << " frames\n";
  return out;
}

}  // namespace skywatch::scaleout::testing
