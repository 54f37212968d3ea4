#pragma once
// The site config's optional "history" section (docs/server.md "Track
// history"): how long the stored track points are kept and how often the
// retention pass runs. Every key optional, the defaults as below:
//   "history": {"thin_after_s": 86400, "thin_interval_s": 1,
//               "delete_after_s": 2592000, "every_s": 60}
// Times are seconds of the tracks' own clock (the rig clock the points are
// stored on), except every_s, which is wall time; the pass also applies the
// evidence media's retention. Read strictly: an unknown key, a wrong type or
// a value out of range is an InputError naming the file and the JSON path.
#include "db/store.h"
#include "engine/io/strict_json.h"

namespace skywatch::server {

struct HistorySettings {
  db::RetentionPolicy retention;
  double every_s = 60;  // wall-clock seconds between retention passes
};

// `site` is the config's top level.
HistorySettings ParseHistorySettings(io::StrictObject& site);

}  // namespace skywatch::server
