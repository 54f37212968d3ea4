#pragma once
// JSON of the engine's events and the store's records, exactly as the API and
// the WebSocket stream send them (docs/server.md, docs/openapi.yaml).
#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/events/events.h"

namespace skywatch::server {

nlohmann::json TrackJson(const events::TrackState& track);
nlohmann::json TrackPointJson(const db::TrackPointRecord& point);
nlohmann::json CameraHealthJson(const events::CameraHealth& camera);
nlohmann::json NodeHealthJson(const events::NodeHealth& node);
nlohmann::json StageJson(const events::StageTiming& stage);
nlohmann::json AlertJson(const db::AlertRecord& alert);
nlohmann::json CalibrationJson(const events::CalibrationProgress& progress);
// {t, frame, cameras: [{camera, candidates: [{x, y, w, h, score[, point][, track_id]}]}]}
nlohmann::json CandidatesJson(const events::CandidateUpdate& update);

db::TrackPointRecord ToTrackPoint(const events::TrackState& track);
db::AlertRecord ToAlertRecord(const events::Alert& alert);

}  // namespace skywatch::server
