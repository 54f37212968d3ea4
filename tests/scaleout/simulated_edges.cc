#include "tests/scaleout/simulated_edges.h"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/pipeline/simulated_cameras.h"
#include "engine/sim/presets.h"

namespace skywatch::scaleout::testing {

TimeNs WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

sim::Scenario DemoLensSite(const std::vector<LensMount>& cameras, double rate_hz,
                           const std::string& patch_json) {
  return sim::ScenarioFromJson(DemoLensSiteJson(cameras, rate_hz, patch_json), "simulated site");
}

std::string DemoLensSiteJson(const std::vector<LensMount>& cameras, double rate_hz,
                             const std::string& patch_json) {
  nlohmann::json doc = nlohmann::json::parse(sim::PresetJson("demo"));
  doc["name"] = "scale-out";
  doc["frame_rate"] = rate_hz;
  const nlohmann::json lens = doc["rig"]["cameras"][0];
  nlohmann::json rig = nlohmann::json::array();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const LensMount& m = cameras[i];
    nlohmann::json c = lens;
    c["id"] = "cam" + std::to_string(i + 1);
    c["mount"] = {{"position", {m.position.x(), m.position.y(), m.position.z()}},
                  {"tilt_deg", m.tilt_deg},
                  {"tilt_azimuth_deg", m.tilt_azimuth_deg},
                  {"roll_deg", 0}};
    rig.push_back(c);
  }
  doc["rig"]["cameras"] = rig;
  doc.merge_patch(nlohmann::json::parse(patch_json));
  return doc.dump();
}

sim::Scenario SimulatedSite(const SimulatedSiteOptions& options) {
  const int n = options.nodes * options.cameras_per_node;
  std::vector<LensMount> cameras;
  for (int i = 0; i < n; ++i) {
    // Tilted 10 degrees outwards, as an array ringing a perimeter would be.
    const double azimuth = 360.0 * i / n;
    const double a = azimuth * M_PI / 180.0;
    cameras.push_back({Eigen::Vector3d(options.ring_radius_m * std::sin(a),
                                       options.ring_radius_m * std::cos(a), 0),
                       10, azimuth});
  }
  const nlohmann::json uav = nlohmann::json::parse(sim::PresetJson("demo"))["uavs"][0];
  nlohmann::json uavs = nlohmann::json::array();
  for (int i = 0; i < options.uavs; ++i) {
    nlohmann::json u = uav;
    u["id"] = "uav" + std::to_string(i + 1);
    // Spread over the ring, 30-50 m up, 4-10 m/s.
    const double a = 2 * M_PI * (i * 0.618034);
    const double r = 0.6 * options.ring_radius_m * std::sqrt((i + 0.5) / options.uavs);
    u["path"] = {{"type", "random"},
                 {"center", {r * std::cos(a), r * std::sin(a), 40}},
                 {"half_extent", {0.8 * options.ring_radius_m, 0.8 * options.ring_radius_m, 10}},
                 {"speed_mps", 4 + (i % 7)}};
    uavs.push_back(u);
  }
  return DemoLensSite(cameras, options.rate_hz, nlohmann::json{{"uavs", uavs}}.dump());
}

std::vector<NodeCameras> SimulatedNodes(const sim::Scenario& scenario, int nodes) {
  const int n = static_cast<int>(scenario.rig.cameras.size());
  std::vector<NodeCameras> out;
  for (int i = 0; i < nodes; ++i) {
    NodeCameras node{"e" + std::to_string(i + 1), {}};
    for (int c = i * n / nodes; c < (i + 1) * n / nodes; ++c)
      node.cameras.push_back(scenario.rig.cameras[static_cast<std::size_t>(c)].id);
    out.push_back(std::move(node));
  }
  return out;
}

std::vector<std::vector<CandidateMessage>> SimulatedMessages(const sim::Scenario& scenario,
                                                             const std::vector<NodeCameras>& nodes,
                                                             std::int64_t frames, TimeNs start,
                                                             std::uint64_t seed) {
  SimulatedObservations simulated(scenario, seed);
  const DetectorFactory detectors = simulated.Detectors();
  const int n = static_cast<int>(scenario.rig.cameras.size());
  std::vector<DetectFunction> detect;
  std::vector<std::string> node_of(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) detect.push_back(detectors(c));
  for (const NodeCameras& node : nodes) {
    for (const CameraId& id : node.cameras)
      node_of[static_cast<std::size_t>(scenario.rig.IndexOf(id))] = node.node;
  }
  const TimeNs period = SecondsToNs(1.0 / scenario.frame_rate);
  std::vector<std::vector<CandidateMessage>> out(static_cast<std::size_t>(frames));
  for (std::int64_t k = 0; k < frames; ++k) {
    for (int c = 0; c < n; ++c) {
      Frame f;
      f.camera = c;
      f.frame_id = k;
      f.time = k * period;
      const CameraId& id = scenario.rig.cameras[static_cast<std::size_t>(c)].id;
      CandidateMessage m;
      m.node = node_of[static_cast<std::size_t>(c)];
      m.camera = id;
      m.frame_id = k;
      m.time = start + f.time;
      m.candidates = ToObservations(0, 0, id, detect[static_cast<std::size_t>(c)](f));
      out[static_cast<std::size_t>(k)].push_back(std::move(m));
    }
  }
  return out;
}

SimulatedEdges::SimulatedEdges(const BrokerSettings& broker, const std::string& site,
                               const std::vector<NodeCameras>& nodes,
                               const std::vector<CameraId>& rig_cameras,
                               std::vector<std::vector<CandidateMessage>> messages, double rate_hz)
    : site_(site),
      nodes_(nodes),
      messages_(std::move(messages)),
      period_(SecondsToNs(1.0 / rate_hz)) {
  for (const NodeCameras& node : nodes_) {
    std::vector<int> index;
    for (const CameraId& id : node.cameras) {
      for (std::size_t c = 0; c < rig_cameras.size(); ++c)
        if (rig_cameras[c] == id) index.push_back(static_cast<int>(c));
    }
    camera_index_.push_back(std::move(index));
    NodeStatus online{node.node, "online", node.cameras, 0};
    NodeStatus lost{node.node, "lost", node.cameras, 0};
    MosquittoClientOptions o;
    o.client_id = "simulated-edge-" + site + "-" + node.node;
    o.broker = broker;
    o.will = LastWill{StatusTopic(site, node.node), EncodeStatus(lost), 1, true};
    const std::string topic = StatusTopic(site, node.node);
    o.on_connect = [topic, online](MosquittoClient& client) mutable {
      online.time = WallNowNs();
      client.Publish(topic, EncodeStatus(online), 1, true);
    };
    clients_.push_back(std::make_unique<MosquittoClient>(o));
  }
  for (std::size_t n = 0; n < nodes_.size(); ++n)
    threads_.emplace_back([this, n] { Run(static_cast<int>(n)); });
}

SimulatedEdges::~SimulatedEdges() {
  stop_ = true;
  for (std::thread& t : threads_) t.join();
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    NodeStatus offline{nodes_[n].node, "offline", nodes_[n].cameras, WallNowNs()};
    clients_[n]->Publish(StatusTopic(site_, nodes_[n].node), EncodeStatus(offline), 1, true);
  }
  clients_.clear();
}

bool SimulatedEdges::connected() const {
  for (const auto& c : clients_)
    if (!c->connected()) return false;
  return true;
}

void SimulatedEdges::Run(int node) {
  const std::string topic = CandidatesTopic(site_, nodes_[static_cast<std::size_t>(node)].node);
  MosquittoClient& client = *clients_[static_cast<std::size_t>(node)];
  for (std::size_t k = 0; k < messages_.size() && !stop_; ++k) {
    const TimeNs due = messages_[k][0].time;
    const TimeNs now = WallNowNs();
    if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    for (int c : camera_index_[static_cast<std::size_t>(node)]) {
      CandidateMessage& m = messages_[k][static_cast<std::size_t>(c)];
      m.sent = WallNowNs();
      if (client.Publish(topic, EncodeCandidates(m), 1, false)) ++published_;
    }
  }
  ++finished_;
}

}  // namespace skywatch::scaleout::testing
