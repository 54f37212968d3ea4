#pragma once
// The live C2 outputs of `serve` (docs/c2.md "Live outputs"): each output
// hears the TrackUpdates (and the alerts) on the bus, keeps at most
// `queue_frames` of them (the oldest is dropped and counted when full: the
// engine is never made to wait) and has its own thread that turns them into
// messages with the output's C2Stream (engine/c2/c2_stream.h: the same
// encoder as `skywatch export`, and for SAPIENT the node's session) and
// sends them. The rig clock is tied to UTC at the first update (epoch = the
// system clock then, minus its t).
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/c2/c2_stream.h"
#include "engine/core/geodetic.h"
#include "engine/events/events.h"
#include "server/app/c2_config.h"
#include "server/app/c2_link.h"

namespace skywatch::server {

// One output's counters as /health and the metrics show them.
struct C2OutputState {
  std::string kind, transport, address;
  bool connected = false;
  std::string session;              // SAPIENT: "registered", "awaiting registration ack", ...
  std::int64_t frames = 0;          // frame sets encoded
  std::int64_t sent = 0;            // messages sent
  std::int64_t lost = 0;            // messages that could not be sent (receiver down)
  std::int64_t dropped_frames = 0;  // frame sets (or alerts) dropped from a full queue
  std::string last_error;
  std::optional<c2::UtcNs> epoch;  // UTC of the rig clock's t = 0, once tied
};
nlohmann::json C2StateJson(const std::vector<C2OutputState>& states);
// The same as Prometheus text (GET /metrics): per output, labelled with its
// index, kind, transport and address, skywatch_c2_connected (gauge) and
// skywatch_c2_{frames,sent,lost,dropped_frames}_total.
std::string C2StateMetrics(const std::vector<C2OutputState>& states);

class C2Outputs {
 public:
  C2Outputs(events::EventBus& bus, const GeodeticPoint& site, const C2Settings& settings);
  ~C2Outputs();  // unsubscribes, then stops every output's thread
  C2Outputs(const C2Outputs&) = delete;
  C2Outputs& operator=(const C2Outputs&) = delete;

  std::vector<C2OutputState> State() const;

 private:
  struct Output;
  void Run(Output* out);
  void Service(Output* out, std::optional<std::variant<c2::C2Frame, c2::C2Alert>> item);
  void Enqueue(const events::TrackUpdate& update);
  void Enqueue(const events::Alert& alert);
  std::optional<c2::UtcNs> Epoch() const;
  std::vector<c2::C2CameraHealth> Cameras() const;

  GeodeticPoint site_;
  std::size_t queue_frames_;
  std::vector<std::unique_ptr<Output>> outputs_;
  mutable std::mutex mutex_;  // epoch_, cameras_
  std::optional<c2::UtcNs> epoch_;
  std::vector<c2::C2CameraHealth> cameras_;
  std::unique_ptr<events::ScopedSubscription> subscription_;  // last: first to go
};

}  // namespace skywatch::server
