#pragma once
// The hub between the engine's EventBus and the server's clients (the
// "dispatcher" of docs/server.md):
//  - subscribes to the bus; its handler never blocks the publisher: track
//    points go to the store's queue, the event itself into a "latest wins"
//    slot (tracks, health, calibration) or a bounded alert queue, and one
//    drain is posted to the io_context (on a strand: drains never overlap,
//    so messages leave in the order the bus delivered them);
//  - the drain serialises each message once and hands the same bytes to every
//    WebSocket client (weak pointers: a client that went away is skipped);
//  - keeps the live state for GET /tracks and GET /health.
#include <boost/asio/io_context.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "engine/events/events.h"
#include "server/http/event_json.h"
#include "server/http/metrics.h"

namespace skywatch::server {

// kTracks and kCandidates are "latest wins" per client (a newer one replaces
// a queued one of the same kind); kOther messages queue.
enum class MessageKind { kTracks, kCandidates, kOther };

// A WebSocket client as the hub sees it.
class StreamClient {
 public:
  virtual ~StreamClient() = default;
  // Called with the hub's lock held: must only queue (post), never block.
  virtual void Send(std::shared_ptr<const std::string> message, MessageKind kind) = 0;
  virtual void Close() = 0;
};

struct HubOptions {
  std::int64_t min_free_disk_bytes = 1LL << 30;  // below: a health warning
  double engine_stale_s = 5.0;                   // no HealthUpdate for longer: "stale"
  std::size_t max_pending_alerts = 10000;
  std::size_t snapshot_alerts = 100;     // unacknowledged alerts sent on connect
  std::size_t snapshot_incidents = 100;  // open incidents sent on connect (newest)
};

class Hub : public std::enable_shared_from_this<Hub> {
 public:
  Hub(boost::asio::io_context& ioc, db::Store& store, Metrics& metrics, HubOptions options = {});

  void Attach(events::EventBus& bus);
  void Detach();

  // Registers a client and queues its snapshot: the latest tracks frame, the
  // health, the latest calibration progress, the unacknowledged alerts and
  // the open incidents.
  void Join(const std::shared_ptr<StreamClient>& client);
  void CloseAll();
  std::size_t ClientCount();

  nlohmann::json LiveTracks();            // GET /tracks
  events::TrackUpdate LiveTrackUpdate();  // the last update (GET /tracks/geojson)
  std::size_t LiveTrackCount();
  nlohmann::json Health();  // GET /health
  // Adds `key` to every health answer, its value from `section` (called on
  // the asking thread, outside the hub's locks; it must be quick). For the
  // parts of a site the hub does not know, e.g. the C2 outputs.
  void AddHealthSection(std::string key, std::function<nlohmann::json()> section);
  // Likewise for GET /metrics: `section` returns Prometheus text (HELP, TYPE
  // and samples) appended to the server's own.
  void AddMetricsSection(std::function<std::string()> section);
  std::string MetricsSections();
  std::optional<events::HealthUpdate> EngineHealth();
  // The newest CameraImage of a camera (GET /cameras/{id}/image).
  std::optional<events::CameraImage> LatestImage(const std::string& camera);

  // Sends an alert (new or changed, e.g. acknowledged) to every client.
  void BroadcastAlert(const db::AlertRecord& alert);
  // Sends the incident's `incident` message (docs/server.md) to every
  // client: its list item as the store has it now, or only its id when
  // deleted. Called when an alert or media go into an incident and after
  // the incident routes changed one.
  void BroadcastIncident(std::int64_t id, IncidentChange change);
  // Sends {"type": "zones", "zones": [...]} to every client (after an edit).
  void BroadcastZones(const nlohmann::json& zones);
  // Sends the current health to every client (the server calls it each second).
  void PublishHealth();

 private:
  void OnEvent(const events::Event& event);
  void ScheduleDrain();
  void Drain();
  void BroadcastLocked(const std::shared_ptr<const std::string>& message, MessageKind kind);

  db::Store& store_;
  Metrics& metrics_;
  HubOptions options_;
  events::EventBus* bus_ = nullptr;
  events::EventBus::SubscriptionId subscription_ = 0;

  // Filled by the bus handler, emptied by Drain().
  std::mutex pending_mutex_;
  std::optional<events::TrackUpdate> pending_tracks_;
  std::optional<events::HealthUpdate> pending_health_;
  std::optional<events::CalibrationProgress> pending_calibration_;
  std::optional<events::CandidateUpdate> pending_candidates_;
  std::deque<events::Alert> pending_alerts_;
  std::optional<events::RecoveryStatus> pending_recovery_;
  bool drain_scheduled_ = false;
  // Drains run one at a time and in the order they were scheduled (the
  // io_context has several threads): two drains side by side could broadcast
  // a newer alert or tracks frame before an older one.
  boost::asio::strand<boost::asio::io_context::executor_type> drain_strand_;
  // Evidence media are written (files, fsync) on a strand of their own, so a
  // slow disk never holds up the live stream's drains.
  boost::asio::strand<boost::asio::io_context::executor_type> evidence_strand_;
  void StoreEvidence(const events::Evidence& evidence);

  // Newest image per camera, replaced by the bus handler (the JPEG bytes are
  // shared, never copied).
  std::mutex images_mutex_;
  std::map<std::string, events::CameraImage> latest_images_;

  // Live state and clients.
  std::mutex state_mutex_;
  std::vector<std::weak_ptr<StreamClient>> clients_;
  events::TrackUpdate live_tracks_;
  std::shared_ptr<const std::string> last_tracks_message_;
  std::shared_ptr<const std::string> last_calibration_message_;
  std::shared_ptr<const std::string> last_recovery_message_;
  std::optional<events::HealthUpdate> engine_health_;
  std::chrono::steady_clock::time_point engine_health_at_;
  std::mutex sections_mutex_;
  std::vector<std::pair<std::string, std::function<nlohmann::json()>>> health_sections_;
  std::vector<std::function<std::string()>> metrics_sections_;
  std::int64_t tracks_seq_ = 0;
};

}  // namespace skywatch::server
