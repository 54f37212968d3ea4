#pragma once
// The scale-out end-to-end tests' site (scaleout_site_test.cc,
// handover_test.cc): the fusion node's mqtt site config over the test's
// broker, `skywatch edge` processes on the demo source, and what the
// fusion node's event bus says (tracks, health).
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/events/events.h"
#include "engine/sim/scenario.h"
#include "server/app/site_config.h"
#include "tests/scaleout/simulated_edges.h"
#include "tests/scaleout/test_broker.h"

namespace skywatch::scaleout::testing {

// The fusion node's site (this process): the scenario's rig, its cameras
// from `nodes` over the test's broker.
inline server::SiteConfig FusionSite(const std::string& name, const std::string& site_id,
                                     const sim::Scenario& scenario, const Broker& broker,
                                     std::vector<NodeCameras> nodes) {
  server::SiteConfig site;
  site.name = name;
  site.source = server::SiteSource::kMqtt;
  site.rig = scenario.rig;
  site.mqtt.broker = broker.Settings();
  site.mqtt.site = site_id;
  site.mqtt.nodes = std::move(nodes);
  for (const auto& node : site.mqtt.nodes)
    for (const auto& c : node.cameras) site.inputs.emplace_back(c, node.node);
  site.mqtt.sync_tolerance = 5'000'000;
  // Five processes on a loaded 2-core machine: a camera's message may come
  // late; the set waits for it (the live default is 100 ms).
  site.mqtt.sync_max_wait = 500'000'000;
  return site;
}

// `skywatch edge` for one node of `site` on the demo source (the demo
// preset, or the scenario file `scenario`), its cameras triggered on the
// wall clock from `start`.
inline std::unique_ptr<ChildProcess> StartEdge(const std::filesystem::path& dir,
                                               const Broker& broker, const server::SiteConfig& site,
                                               const NodeCameras& node, TimeNs start,
                                               const std::string& scenario = "") {
  std::string cameras;
  for (const auto& c : node.cameras) cameras += (cameras.empty() ? "\"" : ", \"") + c + "\"";
  const std::filesystem::path config = dir / (node.node + ".json");
  Write(config, "{\"node\": \"" + node.node + "\", \"site\": \"" + site.mqtt.site +
                    "\", \"broker\": " + broker.BrokerJson() +
                    ", \"source\": {\"type\": \"demo\"}, \"cameras\": [" + cameras +
                    "], \"clock\": {\"start_unix_ms\": " + std::to_string(start / 1'000'000) + "}" +
                    (scenario.empty() ? "" : ", \"scenario\": \"" + scenario + "\"") + "}");
  return std::make_unique<ChildProcess>(
      std::vector<std::string>{SKYWATCH_BINARY, "edge", "--config", config.string()},
      (dir / (node.node + ".log")).string());
}

struct Collected {
  std::mutex mutex;
  std::vector<events::TrackUpdate> tracks;
  std::vector<TimeNs> latency;  // wall clock at the sink minus capture
  std::optional<events::HealthUpdate> health;

  // Keeps the bus's track updates (with their latency) and latest health.
  void Subscribe(events::EventBus& bus) {
    bus.Subscribe([this](const events::Event& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (const auto* t = std::get_if<events::TrackUpdate>(&e)) {
        tracks.push_back(*t);
        latency.push_back(WallNowNs() - SecondsToNs(t->t));
      }
      if (const auto* h = std::get_if<events::HealthUpdate>(&e)) health = *h;
    });
  }

  std::string CameraState(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!health) return "";
    for (const auto& c : health->cameras)
      if (c.id == id) return c.state;
    return "";
  }
  std::string NodeState(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!health) return "";
    for (const auto& n : health->nodes)
      if (n.id == id) return n.state;
    return "";
  }
};

}  // namespace skywatch::scaleout::testing
