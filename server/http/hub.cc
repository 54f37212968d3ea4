#include "server/http/hub.h"

#include <boost/asio/post.hpp>

#include "engine/core/log_line.h"
#include "engine/io/json_text.h"
#include "server/http/event_json.h"
#include "server/http/recovery_api.h"

namespace skywatch::server {

using nlohmann::json;

namespace {
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

std::shared_ptr<const std::string> Message(const json& j) {
  return std::make_shared<const std::string>(DumpJson(j));
}
}  // namespace

Hub::Hub(boost::asio::io_context& ioc, db::Store& store, Metrics& metrics, HubOptions options)
    : store_(store),
      metrics_(metrics),
      options_(options),
      drain_strand_(boost::asio::make_strand(ioc)),
      evidence_strand_(boost::asio::make_strand(ioc)) {}

void Hub::Attach(events::EventBus& bus) {
  Detach();
  bus_ = &bus;
  std::weak_ptr<Hub> weak = shared_from_this();
  subscription_ = bus.Subscribe([weak](const events::Event& event) {
    if (auto self = weak.lock()) self->OnEvent(event);
  });
}

void Hub::Detach() {
  if (bus_ != nullptr) bus_->Unsubscribe(subscription_);
  bus_ = nullptr;
}

void Hub::OnEvent(const events::Event& event) {
  // On the publisher's thread: queue only.
  std::visit(Overloaded{
                 [this](const events::TrackUpdate& update) {
                   ++metrics_.track_updates;
                   std::vector<db::TrackPointRecord> points;
                   points.reserve(update.tracks.size());
                   for (const auto& track : update.tracks) points.push_back(ToTrackPoint(track));
                   store_.AppendTrackPoints(std::move(points));
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_tracks_) ++metrics_.events_coalesced;
                   pending_tracks_ = update;
                 },
                 [this](const events::HealthUpdate& update) {
                   ++metrics_.health_updates;
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_health_) ++metrics_.events_coalesced;
                   pending_health_ = update;
                 },
                 [this](const events::CalibrationProgress& progress) {
                   ++metrics_.calibration_updates;
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_calibration_) ++metrics_.events_coalesced;
                   pending_calibration_ = progress;
                 },
                 [this](const events::CandidateUpdate& update) {
                   ++metrics_.candidate_updates;
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_candidates_) ++metrics_.events_coalesced;
                   pending_candidates_ = update;
                 },
                 [this](const events::CameraImage& image) {
                   ++metrics_.camera_images;
                   std::lock_guard<std::mutex> lock(images_mutex_);
                   latest_images_[image.camera] = image;
                 },
                 [this](const events::RecoveryStatus& status) {
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_recovery_) ++metrics_.events_coalesced;
                   pending_recovery_ = status;
                 },
                 [this](const events::Evidence& evidence) {
                   boost::asio::post(evidence_strand_, [self = shared_from_this(), evidence] {
                     self->StoreEvidence(evidence);
                   });
                 },
                 [this](const events::Alert& alert) {
                   std::lock_guard<std::mutex> lock(pending_mutex_);
                   if (pending_alerts_.size() >= options_.max_pending_alerts) {
                     pending_alerts_.pop_front();
                     ++metrics_.events_coalesced;
                   }
                   pending_alerts_.push_back(alert);
                 },
             },
             event);
  ScheduleDrain();
}

void Hub::StoreEvidence(const events::Evidence& evidence) {
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::map<std::int64_t, std::int64_t> stored;  // incident -> media stored into it here
  for (const events::EvidenceMedia& m : evidence.media) {
    if (!m.bytes) continue;
    db::NewMedia media;
    media.meta.camera = m.camera;
    media.meta.kind = m.kind;
    media.meta.content_type = m.content_type;
    media.meta.t = m.t;
    media.meta.duration_s = m.duration_s;
    media.meta.frames = m.frames;
    media.meta.width = m.width;
    media.meta.height = m.height;
    media.meta.box = m.box;
    media.extension = m.extension;
    media.data = *m.bytes;
    try {
      ++stored[store_.AddMedia(evidence.track_id, evidence.t, media, now).incident_id];
      ++metrics_.evidence_media;
    } catch (const std::exception& e) {
      // A full disk loses the evidence, never the tracking; the metric and
      // the log say so.
      ++metrics_.evidence_failures;
      LogLine("skywatch serve: storing evidence of track ", evidence.track_id,
              " failed: ", e.what());
    }
  }
  for (const auto& [id, count] : stored) {
    // An incident holding only these media was made for them (an alert
    // that could not be stored, or evidence after the incident gap).
    std::optional<db::IncidentRecord> incident;
    try {
      incident = store_.GetIncident(id);
    } catch (const std::exception&) {
    }
    if (!incident) continue;
    const bool created = incident->alert_count == 0 && incident->media_count == count;
    BroadcastIncident(id, created ? IncidentChange::kCreated : IncidentChange::kUpdated);
  }
}

void Hub::ScheduleDrain() {
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    if (drain_scheduled_) return;
    drain_scheduled_ = true;
  }
  boost::asio::post(drain_strand_, [self = shared_from_this()] { self->Drain(); });
}

void Hub::Drain() {
  std::optional<events::TrackUpdate> tracks;
  std::optional<events::HealthUpdate> health;
  std::optional<events::CalibrationProgress> calibration;
  std::optional<events::CandidateUpdate> candidates;
  std::deque<events::Alert> alerts;
  std::optional<events::RecoveryStatus> recovery;
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    tracks.swap(pending_tracks_);
    health.swap(pending_health_);
    calibration.swap(pending_calibration_);
    candidates.swap(pending_candidates_);
    alerts.swap(pending_alerts_);
    recovery.swap(pending_recovery_);
    drain_scheduled_ = false;
  }
  if (tracks) {
    json envelope = {{"type", "tracks"}, {"t", tracks->t}, {"frame", tracks->frame}};
    json list = json::array();
    for (const auto& track : tracks->tracks) list.push_back(TrackJson(track));
    std::lock_guard<std::mutex> lock(state_mutex_);
    envelope["seq"] = ++tracks_seq_;
    envelope["tracks"] = std::move(list);
    live_tracks_ = std::move(*tracks);
    last_tracks_message_ = Message(envelope);
    BroadcastLocked(last_tracks_message_, MessageKind::kTracks);
  }
  if (candidates) {
    json envelope = CandidatesJson(*candidates);
    envelope["type"] = "candidates";
    auto message = Message(envelope);
    std::lock_guard<std::mutex> lock(state_mutex_);
    BroadcastLocked(message, MessageKind::kCandidates);
  }
  if (calibration) {
    json envelope = CalibrationJson(*calibration);
    envelope["type"] = "calibration";
    std::lock_guard<std::mutex> lock(state_mutex_);
    last_calibration_message_ = Message(envelope);
    BroadcastLocked(last_calibration_message_, MessageKind::kOther);
  }
  if (recovery) {
    json envelope = RecoveryStatusJson(*recovery);
    envelope["type"] = "recovery";
    std::lock_guard<std::mutex> lock(state_mutex_);
    last_recovery_message_ = Message(envelope);
    BroadcastLocked(last_recovery_message_, MessageKind::kOther);
  }
  for (const auto& alert : alerts) {
    db::AlertRecord record = ToAlertRecord(alert);
    std::optional<db::IncidentRecord> incident;
    try {
      record.id = store_.AddAlert(record);
      if (const auto stored = store_.GetAlert(record.id)) record = *stored;  // its incident
      if (record.incident_id != 0) incident = store_.GetIncident(record.incident_id);
    } catch (const std::exception& e) {
      // Still shown live; the store's failure is visible in the logs.
      LogLine("skywatch serve: storing alert failed: ", e.what());
    }
    ++metrics_.alerts;
    BroadcastAlert(record);
    if (incident) {
      // The alert's incident, new when the alert is all it holds.
      const bool created = incident->alert_count == 1 && incident->media_count == 0;
      BroadcastIncident(incident->id,
                        created ? IncidentChange::kCreated : IncidentChange::kUpdated);
    }
  }
  if (health) {
    {
      std::lock_guard<std::mutex> lock(state_mutex_);
      engine_health_ = std::move(*health);
      engine_health_at_ = std::chrono::steady_clock::now();
    }
    PublishHealth();
  }
}

std::optional<events::CameraImage> Hub::LatestImage(const std::string& camera) {
  std::lock_guard<std::mutex> lock(images_mutex_);
  const auto it = latest_images_.find(camera);
  if (it == latest_images_.end()) return std::nullopt;
  return it->second;
}

void Hub::BroadcastLocked(const std::shared_ptr<const std::string>& message, MessageKind kind) {
  // Sends to the live clients and compacts the list in place (no self-move:
  // a moved-to-itself weak_ptr is empty in libstdc++).
  std::size_t live = 0;
  for (std::size_t i = 0; i < clients_.size(); ++i) {
    if (auto client = clients_[i].lock()) {
      client->Send(message, kind);
      if (live != i) clients_[live] = std::move(clients_[i]);
      ++live;
    }
  }
  clients_.resize(live);
}

void Hub::BroadcastAlert(const db::AlertRecord& alert) {
  json envelope = AlertJson(alert);
  envelope["type"] = "alert";
  auto message = Message(envelope);
  std::lock_guard<std::mutex> lock(state_mutex_);
  BroadcastLocked(message, MessageKind::kOther);
}

void Hub::BroadcastIncident(std::int64_t id, IncidentChange change) {
  std::optional<json> item;
  if (change != IncidentChange::kDeleted) {
    try {
      const auto incident = store_.GetIncident(id);
      if (!incident) return;  // deleted meanwhile: its own message says so
      item = IncidentListJson(store_, *incident);
    } catch (const std::exception& e) {
      LogLine("skywatch serve: reading incident ", id, " failed: ", e.what());
      return;
    }
  }
  auto message = Message(IncidentMessageJson(change, id, item ? &*item : nullptr));
  std::lock_guard<std::mutex> lock(state_mutex_);
  BroadcastLocked(message, MessageKind::kOther);
}

void Hub::BroadcastZones(const json& zones) {
  auto message = Message({{"type", "zones"}, {"zones", zones}});
  std::lock_guard<std::mutex> lock(state_mutex_);
  BroadcastLocked(message, MessageKind::kOther);
}

void Hub::PublishHealth() {
  json envelope = Health();
  envelope["type"] = "health";
  auto message = Message(envelope);
  std::lock_guard<std::mutex> lock(state_mutex_);
  BroadcastLocked(message, MessageKind::kOther);
}

void Hub::Join(const std::shared_ptr<StreamClient>& client) {
  json health = Health();
  health["type"] = "health";
  auto health_message = Message(health);
  std::lock_guard<std::mutex> lock(state_mutex_);
  clients_.push_back(client);
  if (last_tracks_message_) client->Send(last_tracks_message_, MessageKind::kTracks);
  client->Send(health_message, MessageKind::kOther);
  if (last_calibration_message_) client->Send(last_calibration_message_, MessageKind::kOther);
  if (last_recovery_message_) client->Send(last_recovery_message_, MessageKind::kOther);
  // Inside the lock, so an alert stored meanwhile is either here or broadcast
  // to this client afterwards (possibly both: clients key alerts by id).
  std::vector<db::AlertRecord> alerts;
  try {
    alerts = store_.Alerts(options_.snapshot_alerts);
  } catch (const std::exception& e) {
    LogLine("skywatch serve: reading alerts failed: ", e.what());
  }
  for (auto it = alerts.rbegin(); it != alerts.rend(); ++it) {
    if (it->acknowledged_by) continue;
    json envelope = AlertJson(*it);
    envelope["type"] = "alert";
    client->Send(Message(envelope), MessageKind::kOther);
  }
  // The open incidents, oldest first, each as an `updated` message (the
  // incident as it is now; clients key incidents by id).
  try {
    db::IncidentFilter open;
    open.acknowledged = false;
    open.limit = options_.snapshot_incidents;
    const auto incidents = store_.Incidents(open);
    for (auto it = incidents.rbegin(); it != incidents.rend(); ++it) {
      const json item = IncidentListJson(store_, *it);
      client->Send(Message(IncidentMessageJson(IncidentChange::kUpdated, it->id, &item)),
                   MessageKind::kOther);
    }
  } catch (const std::exception& e) {
    LogLine("skywatch serve: reading incidents failed: ", e.what());
  }
}

void Hub::CloseAll() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  for (auto& weak : clients_) {
    if (auto client = weak.lock()) client->Close();
  }
  clients_.clear();
}

std::size_t Hub::ClientCount() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  std::size_t n = 0;
  for (auto& weak : clients_) n += weak.expired() ? 0 : 1;
  return n;
}

json Hub::LiveTracks() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  json list = json::array();
  for (const auto& track : live_tracks_.tracks) list.push_back(TrackJson(track));
  return list;
}

events::TrackUpdate Hub::LiveTrackUpdate() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return live_tracks_;
}

std::size_t Hub::LiveTrackCount() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return live_tracks_.tracks.size();
}

std::optional<events::HealthUpdate> Hub::EngineHealth() {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return engine_health_;
}

void Hub::AddHealthSection(std::string key, std::function<json()> section) {
  std::lock_guard<std::mutex> lock(sections_mutex_);
  health_sections_.emplace_back(std::move(key), std::move(section));
}

void Hub::AddMetricsSection(std::function<std::string()> section) {
  std::lock_guard<std::mutex> lock(sections_mutex_);
  metrics_sections_.push_back(std::move(section));
}

std::string Hub::MetricsSections() {
  std::vector<std::function<std::string()>> sections;
  {
    std::lock_guard<std::mutex> lock(sections_mutex_);
    sections = metrics_sections_;
  }
  std::string out;
  for (const auto& section : sections) out += section();
  return out;
}

json Hub::Health() {
  std::optional<events::HealthUpdate> engine;
  double age_s = 0;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    engine = engine_health_;
    age_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - engine_health_at_).count();
  }
  json cameras = json::array();
  json stages = json::array();
  json health = {{"status", "ok"}};
  if (engine) {
    for (const auto& camera : engine->cameras) cameras.push_back(CameraHealthJson(camera));
    for (const auto& stage : engine->stages) stages.push_back(StageJson(stage));
    health["t"] = engine->t;
    health["engine"] = age_s > options_.engine_stale_s ? "stale" : "running";
    health["engine_update_age_s"] = age_s;
  } else {
    health["engine"] = "none";  // nothing has published health yet
  }
  health["cameras"] = std::move(cameras);
  health["fps"] = engine ? engine->fps : 0.0;
  health["stages"] = std::move(stages);
  if (engine && !engine->nodes.empty()) {  // a scaled-out site (docs/scale-out.md)
    json nodes = json::array();
    for (const auto& node : engine->nodes) nodes.push_back(NodeHealthJson(node));
    health["nodes"] = std::move(nodes);
  }
  if (engine && engine->split_latency)
    health["split_latency"] = SplitLatencyJson(*engine->split_latency);
  json warnings = json::array();
  try {
    const db::StoreStats stats = store_.Stats();
    health["store"] = {{"queued_points", stats.queued_points},
                       {"written_points", stats.written_points},
                       {"dropped_points", stats.dropped_points},
                       {"db_bytes", stats.db_bytes},
                       {"disk_free_bytes", stats.disk_free_bytes}};
    if (stats.disk_free_bytes >= 0 && stats.disk_free_bytes < options_.min_free_disk_bytes) {
      warnings.push_back("disk: only " + std::to_string(stats.disk_free_bytes / (1 << 20)) +
                         " MiB free where the database lives");
    }
    if (stats.dropped_points > 0) {
      warnings.push_back("store: " + std::to_string(stats.dropped_points) +
                         " track points could not be stored");
    }
  } catch (const std::exception& e) {
    warnings.push_back(std::string("store: ") + e.what());
  }
  if (engine && age_s > options_.engine_stale_s) {
    warnings.push_back("engine: no health update for " + std::to_string(age_s) + " s");
  }
  if (!warnings.empty()) health["status"] = "warning";
  health["warnings"] = std::move(warnings);
  std::vector<std::pair<std::string, std::function<json()>>> sections;
  {
    std::lock_guard<std::mutex> lock(sections_mutex_);
    sections = health_sections_;
  }
  for (const auto& [key, section] : sections) health[key] = section();
  health["clients"] = ClientCount();
  return health;
}

}  // namespace skywatch::server
