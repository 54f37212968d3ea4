#pragma once
// The site config's optional "evidence" section (docs/server.md "Evidence"):
// the alert recorder's ring buffers and clips, the media retention and how
// alerts group into incidents. Every key optional, the defaults as below:
//   "evidence": {"ring": {"seconds": 12, "fps": 10, "max_bytes": 268435456},
//                "pre_s": 5, "post_s": 5, "cooldown_s": 60,
//                "clip_max_side": 640, "jpeg_quality": 85,
//                "retention": {"max_age_s": 2592000, "max_bytes": 21474836480,
//                              "min_free_bytes": 536870912},
//                "incidents": {"gap_s": 300, "join_window_s": 30, "join_radius_m": 100}}
// (the demo's ring keeps every render: "fps" 0). Read strictly: an unknown
// key, a wrong type or a value out of range is an InputError naming the file
// and the JSON path.
#include "db/store.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/io/strict_json.h"

namespace skywatch::server {

struct EvidenceSettings {
  evidence::EvidenceOptions recorder;
  db::MediaRetentionPolicy retention;
  db::IncidentGrouping incidents;
};

// What serve runs with when the config says nothing: the engine's recorder
// defaults (with `simulated_frames`, the demo's simulated cameras, which
// have no full-size frames: every console render kept, 32 px boxes) and a
// 512 MiB free-space floor for the media.
EvidenceSettings DefaultEvidenceSettings(bool simulated_frames);

// `site` is the config's top level.
EvidenceSettings ParseEvidenceSettings(io::StrictObject& site, bool simulated_frames);

}  // namespace skywatch::server
