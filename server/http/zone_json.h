#pragma once
// Protected zones as JSON (docs/server.md "Zones"), the one format used by the
// site config, the API (GET/POST/PUT /zones) and the store:
//   {"id": "tower", "type": "cylinder", "center": [x, y], "radius": r, "z_min": 0, "z_max": 80}
//   {"id": "runway", "type": "prism", "polygon": [[x, y], ...], "z_min": 0, "z_max": 120}
// World frame (the rig's), metres, z up. Unknown keys are refused.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/store.h"
#include "engine/alerts/zone.h"
#include "engine/alerts/zone_alerter.h"

namespace skywatch::server {

// InputError "<source>: <path>: <problem>" on a bad zone (also geometry:
// a self-intersecting polygon, z_min >= z_max, ...). Ids are 1-64 characters
// of [A-Za-z0-9_.-].
alerts::Zone ParseZone(const nlohmann::json& value, const std::string& path,
                       const std::string& source);
nlohmann::json ZoneJson(const alerts::Zone& zone);

// The rule parameters ("alerts" of the site config): predict_horizon_s,
// min_speed_mps, loiter_s, rearm_s, each optional.
alerts::AlertRules ParseAlertRules(const nlohmann::json& value, const std::string& path,
                                   const std::string& source);

// Every stored zone, parsed. A stored zone that no longer parses is skipped
// and reported on stderr (it cannot be: the API validates before storing).
std::vector<alerts::Zone> StoredZones(db::Store& store);

}  // namespace skywatch::server
