#include "server/http/event_json.h"

#include "server/http/api.h"

namespace skywatch::server {

using nlohmann::json;

json TrackJson(const events::TrackState& track) {
  json j = {{"id", track.id},
            {"t", track.t},
            {"position", track.position},
            {"velocity", track.velocity},
            {"covariance", track.covariance},
            {"state", track.state},
            {"class", TargetClassName(track.target_class)},
            {"class_score", track.class_score}};
  if (!track.merged_with.empty()) j["merged_with"] = track.merged_with;
  return j;
}

json TrackPointJson(const db::TrackPointRecord& point) {
  return {{"id", point.track_id},
          {"t", point.t},
          {"position", point.position},
          {"velocity", point.velocity},
          {"covariance", point.covariance},
          {"state", point.state},
          {"class", TargetClassName(point.target_class)},
          {"class_score", point.class_score}};
}

json CameraHealthJson(const events::CameraHealth& camera) {
  return {{"id", camera.id},
          {"state", camera.state},
          {"fps", camera.fps},
          {"drops", camera.drops},
          {"last_frame_age_s", camera.last_frame_age_s}};
}

json NodeHealthJson(const events::NodeHealth& node) {
  return {{"id", node.id},
          {"state", node.state},
          {"clock_offset_ms", node.clock_offset_ms},
          {"messages", node.messages},
          {"rejected", node.rejected},
          {"cameras", node.cameras}};
}

json SplitLatencyJson(const events::SplitLatency& split) {
  return {{"sets", split.sets},
          {"p50_ms", split.p50_ms},
          {"p99_ms", split.p99_ms},
          {"max_ms", split.max_ms}};
}

json StageJson(const events::StageTiming& stage) {
  return {{"stage", stage.stage}, {"mean_ms", stage.mean_ms}, {"p99_ms", stage.p99_ms}};
}

json AlertJson(const db::AlertRecord& alert) {
  json j = {{"id", alert.id},
            {"t", alert.t},
            {"kind", alert.kind},
            {"track_id", alert.track_id},
            {"zone", alert.zone},
            {"message", alert.message},
            {"acknowledged", alert.acknowledged_by.has_value()}};
  if (alert.acknowledged_by) {
    j["acknowledged_by"] = *alert.acknowledged_by;
    j["acknowledged_at"] = alert.acknowledged_at;
  }
  if (alert.incident_id != 0) j["incident_id"] = alert.incident_id;
  if (alert.position) j["position"] = *alert.position;
  return j;
}

std::string MediaUrl(const db::MediaRecord& media) {
  return std::string(kApiPrefix) + "/incidents/" + std::to_string(media.incident_id) + "/media/" +
         std::to_string(media.id);
}

json IncidentJson(const db::IncidentRecord& i) {
  json j = {{"id", i.id},
            {"track_id", i.track_id},
            {"track_ids", i.track_ids},
            {"first_t", i.first_t},
            {"last_t", i.last_t},
            {"created_at", i.created_at},
            {"alert_count", i.alert_count},
            {"media_count", i.media_count},
            {"media_bytes", i.media_bytes},
            {"acknowledged", i.acknowledged_by.has_value()},
            {"notes", i.notes},
            {"exported", i.exported_at.has_value()}};
  if (i.acknowledged_by) {
    j["acknowledged_by"] = *i.acknowledged_by;
    j["acknowledged_at"] = i.acknowledged_at;
  }
  if (i.exported_at) j["exported_at"] = *i.exported_at;
  return j;
}

json IncidentListJson(db::Store& store, const db::IncidentRecord& incident) {
  json j = IncidentJson(incident);
  for (const auto& m : store.IncidentMedia(incident.id)) {
    if (m.kind == "snapshot") {
      j["thumbnail"] = MediaUrl(m);
      break;
    }
  }
  return j;
}

json IncidentMessageJson(IncidentChange change, std::int64_t id, const json* incident) {
  const char* event = change == IncidentChange::kCreated   ? "created"
                      : change == IncidentChange::kUpdated ? "updated"
                                                           : "deleted";
  json j = {{"type", "incident"}, {"event", event}, {"id", id}};
  if (incident != nullptr && change != IncidentChange::kDeleted) j["incident"] = *incident;
  return j;
}

json CalibrationJson(const events::CalibrationProgress& progress) {
  return {{"t", progress.t},
          {"stage", progress.stage},
          {"progress", progress.progress},
          {"message", progress.message}};
}

json CandidatesJson(const events::CandidateUpdate& update) {
  json cameras = json::array();
  for (const auto& camera : update.cameras) {
    json list = json::array();
    for (const auto& c : camera.candidates) {
      json j = {{"x", c.x}, {"y", c.y}, {"w", c.w}, {"h", c.h}, {"score", c.score}};
      if (c.point >= 0) j["point"] = c.point;
      if (c.track_id >= 0) j["track_id"] = c.track_id;
      list.push_back(std::move(j));
    }
    cameras.push_back({{"camera", camera.camera}, {"candidates", std::move(list)}});
  }
  return {{"t", update.t}, {"frame", update.frame}, {"cameras", std::move(cameras)}};
}

db::TrackPointRecord ToTrackPoint(const events::TrackState& track) {
  db::TrackPointRecord p;
  p.track_id = track.id;
  p.t = track.t;
  p.position = track.position;
  p.velocity = track.velocity;
  p.covariance = track.covariance;
  p.state = track.state;
  p.target_class = track.target_class;
  p.class_score = track.class_score;
  return p;
}

db::AlertRecord ToAlertRecord(const events::Alert& alert) {
  db::AlertRecord a;
  a.t = alert.t;
  a.kind = alert.kind;
  a.track_id = alert.track_id;
  a.zone = alert.zone;
  a.message = alert.message;
  a.position = alert.position;
  return a;
}

}  // namespace skywatch::server
