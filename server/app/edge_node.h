#pragma once
// An edge node of a scaled-out site (`skywatch edge --config edge.json`,
// docs/scale-out.md): the site's capture and per-camera detect stage (the
// pipeline's, as `serve` runs them) for the node's cameras, and each
// camera-frame's candidates published on the broker; fusion, tracking and
// serving are the fusion node's. The edge config:
//
//   {"node": "edge1", "site": "north",
//    "broker": {"host": ..., "port": ..., "username": ..., "password_file": ...},
//    "source": <a site config's source: demo, video or aravis>,
//    "rig": <as in a site config; not for demo>, "detector": {...},
//    "cameras": ["cam1", ...],       (demo only: which of the preset's cameras)
//    "preset": "demo", "seed": 1,    (demo only: the simulated scenario, a
//    or "scenario": "file.json",      preset or a scenario file)
//    "clock": {"start_unix_ms": ...}} (recordings and demo: the wall time of
//                                      frame time 0, the same on every node)
//
// Strict as the site config: InputError naming the file and JSON path.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "server/app/site_config.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::server {

struct EdgeConfig {
  std::string node;
  std::string site;
  scaleout::BrokerSettings broker;
  SiteConfig cameras;             // source, rig, detector (the site config's)
  std::vector<int> camera_index;  // which rig cameras (rig order), all but for demo
  Rig rig;                        // the cameras' rig (the preset's for demo)
  std::string preset = "demo";
  std::string scenario_file;  // demo: a scenario file instead of the preset (absolute)
  std::uint64_t seed = 1;
  std::optional<TimeNs> start;  // wall-clock ns of frame time 0 (not for aravis)
};

EdgeConfig ParseEdgeConfig(const std::string& text, const std::string& source,
                           const std::string& base_dir);
EdgeConfig ReadEdgeConfig(const std::string& path);

class EdgeNode {
 public:
  explicit EdgeNode(const EdgeConfig& config);  // starts capturing and publishing
  ~EdgeNode();                                  // publishes "offline" (retained) and disconnects
  EdgeNode(const EdgeNode&) = delete;
  EdgeNode& operator=(const EdgeNode&) = delete;
  std::int64_t published() const;
  std::string Describe() const;  // one line: node, cameras, broker

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `skywatch edge`: runs until SIGINT or SIGTERM; 0 after a clean stop.
int RunEdge(const std::string& config_path);

}  // namespace skywatch::server
