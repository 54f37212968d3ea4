#include "server/http/event_json.h"

namespace skywatch::server {

using nlohmann::json;

json TrackJson(const events::TrackState& track) {
  return {{"id", track.id},
          {"t", track.t},
          {"position", track.position},
          {"velocity", track.velocity},
          {"covariance", track.covariance},
          {"state", track.state},
          {"class", TargetClassName(track.target_class)},
          {"class_score", track.class_score}};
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
  return a;
}

}  // namespace skywatch::server
