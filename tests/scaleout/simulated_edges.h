#pragma once
// Edge nodes played in-process for the scale-out's benchmarks and tests
// (docs/scale-out.md "Tests and numbers"): a simulated site of N nodes x M
// cameras (a ring of the demo's 160-degree lenses, UAVs on random paths,
// the demo's observation noise, misses and clutter), every camera-frame's
// candidates as the version-1 message an edge publishes, and publishers
// that send them over a broker on the wall clock as `skywatch edge` does
// (one MQTT connection per node, stamped when sent).
#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "engine/sim/scenario.h"
#include "server/scaleout/candidate_inbox.h"
#include "server/scaleout/candidate_message.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::scaleout::testing {

struct SimulatedSiteOptions {
  int nodes = 4;
  int cameras_per_node = 4;
  int uavs = 20;
  double rate_hz = 30;
  double ring_radius_m = 30;  // the cameras, on a circle round the origin
};

// The demo preset with its rig replaced by the ring and its UAVs by
// `uavs` random flights at 30-50 m over it (the demo's birds stay).
sim::Scenario SimulatedSite(const SimulatedSiteOptions& options);

// A camera of the demo's lens on the ground ("cam<i+1>" in order).
struct LensMount {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double tilt_deg = 0, tilt_azimuth_deg = 0;
};
// The demo preset with these cameras as its rig, then `patch` merged into
// the scenario's JSON (RFC 7396: e.g. its "uavs", "birds", "observations").
sim::Scenario DemoLensSite(const std::vector<LensMount>& cameras, double rate_hz,
                           const std::string& patch_json = "{}");
// The same scenario as JSON text (a scenario file, e.g. for `skywatch edge`).
std::string DemoLensSiteJson(const std::vector<LensMount>& cameras, double rate_hz,
                             const std::string& patch_json = "{}");
// Node i ("e1", "e2", ...) serves cameras [i * per_node, (i + 1) * per_node).
std::vector<NodeCameras> SimulatedNodes(const sim::Scenario& scenario, int nodes);

// messages[k][c]: rig camera c's message of frame k (the simulator's
// observation mode, seed `seed`), stamped start + k / rate on the node's
// clock; `sent` is left 0 (set when published).
std::vector<std::vector<CandidateMessage>> SimulatedMessages(const sim::Scenario& scenario,
                                                             const std::vector<NodeCameras>& nodes,
                                                             std::int64_t frames, TimeNs start,
                                                             std::uint64_t seed = 1);

// The nodes publishing `messages` on `site`'s topics: node n's cameras of
// frame k at wall time start + k / rate (start: messages[0][0].time), each
// stamped `sent` just before its Publish. Each node has its own connection
// (with the status topic and last will an edge has) and thread.
class SimulatedEdges {
 public:
  SimulatedEdges(const BrokerSettings& broker, const std::string& site,
                 const std::vector<NodeCameras>& nodes, const std::vector<CameraId>& rig_cameras,
                 std::vector<std::vector<CandidateMessage>> messages, double rate_hz);
  ~SimulatedEdges();  // stops publishing, disconnects cleanly ("offline")
  bool connected() const;
  bool done() const { return finished_.load() == static_cast<int>(threads_.size()); }
  std::int64_t published() const { return published_.load(); }

 private:
  void Run(int node);

  std::string site_;
  std::vector<NodeCameras> nodes_;
  std::vector<std::vector<int>> camera_index_;  // per node, rig indices
  std::vector<std::vector<CandidateMessage>> messages_;
  TimeNs period_ = 0;
  std::vector<std::unique_ptr<MosquittoClient>> clients_;
  std::atomic<bool> stop_{false};
  std::atomic<int> finished_{0};
  std::atomic<std::int64_t> published_{0};
  std::vector<std::thread> threads_;
};

TimeNs WallNowNs();

}  // namespace skywatch::scaleout::testing
