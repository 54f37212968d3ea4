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
nlohmann::json SplitLatencyJson(const events::SplitLatency& split);
nlohmann::json StageJson(const events::StageTiming& stage);
// The alert; `incident_id` when the store grouped it into an incident.
nlohmann::json AlertJson(const db::AlertRecord& alert);
nlohmann::json CalibrationJson(const events::CalibrationProgress& progress);
// {t, frame, cameras: [{camera, candidates: [{x, y, w, h, score[, point][, track_id]}]}]}
nlohmann::json CandidatesJson(const events::CandidateUpdate& update);

// GET /api/v1/incidents/{id}/media/{media_id} of a medium.
std::string MediaUrl(const db::MediaRecord& media);
// An incident's own fields (docs/openapi.yaml Incident).
nlohmann::json IncidentJson(const db::IncidentRecord& incident);
// An item of GET /incidents: IncidentJson plus `thumbnail`, the URL of its
// first snapshot when it has one.
nlohmann::json IncidentListJson(db::Store& store, const db::IncidentRecord& incident);

// How an incident changed: the `event` of the `incident` stream message.
enum class IncidentChange { kCreated, kUpdated, kDeleted };
// {type: "incident", event: created|updated|deleted, id[, incident]}; the
// incident (an item of GET /incidents) is absent when it was deleted.
nlohmann::json IncidentMessageJson(IncidentChange change, std::int64_t id,
                                   const nlohmann::json* incident);

db::TrackPointRecord ToTrackPoint(const events::TrackState& track);
db::AlertRecord ToAlertRecord(const events::Alert& alert);

}  // namespace skywatch::server
