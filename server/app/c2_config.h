#pragma once
// The site config's optional "c2" section (docs/c2.md "Live outputs"):
//   "c2": {"site": {"lat_deg": .., "lon_deg": .., "alt_m": ..},   (demo only)
//          "queue_frames": 8,
//          "outputs": [{"kind": "cot", "transport": "udp", "address": "239.2.3.1:6969",
//                       "rate_hz": 0, "affiliation": "u", "stale_s": 5, "uid_prefix": "skywatch"},
//                      {"kind": "cot", "transport": "tcp", "address": "10.0.0.5:8087"},
//                      {"kind": "asterix", "address": "10.0.0.6:8600", "sac": 0, "sic": 1,
//                       "service_id": 1}]}
// Read strictly: errors are an InputError naming the file and the JSON path.
#include <optional>
#include <string>
#include <vector>

#include "engine/c2/c2_encoder.h"
#include "engine/core/geodetic.h"
#include "engine/io/strict_json.h"
#include "server/app/c2_link.h"

namespace skywatch::server {

struct C2OutputSettings {
  c2::C2Format format = c2::C2Format::kCot;
  C2Transport transport = C2Transport::kUdp;
  std::string address;  // "a.b.c.d:port" as configured
  C2Address endpoint;
  double rate_hz = 0;  // frame sets per second at most; 0 = every one
  c2::C2Options options;
};

struct C2Settings {
  std::optional<GeodeticPoint> site;  // the demo's origin (a rig's own otherwise)
  std::vector<C2OutputSettings> outputs;
  std::size_t queue_frames = 8;
  C2LinkOptions link;
};

// `site` is the config's top level; `rig_site` the rig's origin (none for
// the demo, whose "c2" must then give "site"); `demo`: the source.
C2Settings ParseC2Settings(io::StrictObject& site, const std::optional<GeodeticPoint>& rig_site,
                           bool demo);

}  // namespace skywatch::server
