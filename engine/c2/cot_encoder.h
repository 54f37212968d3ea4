#pragma once
// Cursor on Target (TAK): one XML <event> per track (docs/c2.md "Cursor on
// Target", ../shared/reference/c2/cot/README.md). One line, no newline, with
// its XML declaration: what a UDP datagram carries and what one line of
// `skywatch export cot` holds.
#include <string>

#include "engine/c2/c2_track.h"
#include "engine/c2/utc_time.h"
#include "engine/geo/site_frame.h"

namespace skywatch::c2 {

struct CotOptions {
  std::string uid_prefix = "skywatch";  // uid = <prefix>-track-<id>, callsign <prefix>-<id>
  char affiliation = 'u';               // f h u p a n s j k (the CoT type's second letter)
  double stale_s = 5;                   // stale = time + stale_s
  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// The CoT type: "a-<affiliation>-A-M-H-Q" (UAV, rotary) for a drone,
// "a-<affiliation>-A" (air track) for every other class and for none.
std::string CotType(const CotOptions& options, const C2Track& track);

std::string EncodeCotEvent(const CotOptions& options, const geo::SiteFrame& site, UtcNs time,
                           const C2Track& track);

}  // namespace skywatch::c2
