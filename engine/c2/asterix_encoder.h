#pragma once
// ASTERIX CAT062 (SDPS system tracks) as sent in UDP datagrams (docs/c2.md
// "ASTERIX", ../shared/reference/c2/asterix/README.md): one data block per
// frame set, one record per track, items in FRN order.
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include "engine/c2/c2_track.h"
#include "engine/c2/utc_time.h"
#include "engine/geo/site_frame.h"

namespace skywatch::c2 {

struct AsterixOptions {
  int sac = 0;         // I062/010 system area code, 0..255
  int sic = 1;         // I062/010 system identification code, 0..255
  int service_id = 1;  // I062/015, 0..255
  void Check() const;  // throws std::invalid_argument naming the field
};

// Items of every record: I062/010, 015, 070 (time of track, 1/128 s since
// midnight UTC), 105 (WGS84 lat/lon, 180/2^25 deg), 185 (VX east, VY north at
// the target, 0.25 m/s), 040 (track number: id mod 65536), 080 (track status:
// monosensor, geometric height more reliable, height by triangulation,
// confirmed; TSB on a track's first record), 130 (geometric height above the
// WGS84 ellipsoid, 6.25 ft), 220 (rate of climb, 6.25 ft/min). Values beyond
// an item's range are clamped to it. The encoder remembers which tracks it
// has sent (for TSB), so one encoder serves one stream.
class Cat062Encoder {
 public:
  explicit Cat062Encoder(AsterixOptions options);

  // One data block: CAT 62, LEN, a record per track. Tracks after the
  // 65535-octet limit of a block are left out (counted in dropped()).
  std::string EncodeBlock(const geo::SiteFrame& site, UtcNs time,
                          const std::vector<C2Track>& tracks);
  std::int64_t dropped() const { return dropped_; }

 private:
  AsterixOptions options_;
  std::unordered_set<TrackId> seen_;
  std::int64_t dropped_ = 0;
};

}  // namespace skywatch::c2
