#pragma once
// SAPIENT (BSI Flex 335 v2.0) sensor-node messages (docs/c2.md "SAPIENT"):
// one SapientMessage holding a DetectionReport per track, framed as on the
// TCP link (a 4-byte little-endian length, then the message).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/c2/c2_track.h"
#include "engine/c2/utc_time.h"
#include "engine/core/geodetic.h"
#include "engine/geo/site_frame.h"

namespace skywatch::c2 {

struct SapientOptions {
  std::string node_id;  // lower-case version-4 UUID of this node
  // Start of the session (export: the epoch; live: serve's start), in the
  // object ids' time field: ids of a restarted node's tracks do not collide.
  UtcNs session_start = 0;
  // The live node only (docs/c2.md "Live SAPIENT"): the StatusReport
  // heartbeat period and the cameras whose health it reports.
  double heartbeat_s = 5;
  std::vector<std::string> cameras;
  void Check() const;  // throws std::invalid_argument naming the field
};

// The node id a site gets unless told: a version-4 UUID from its origin, so
// that exports and the live node of one site agree.
std::string DefaultSapientNodeId(const GeodeticPoint& site);

// The serialised SapientMessage (unframed) for `track` at frame `frame`,
// sent at `time` (the envelope's timestamp).
std::string EncodeSapientDetection(const SapientOptions& options, const geo::SiteFrame& site,
                                   UtcNs time, FrameIndex frame, const C2Track& track);
// 4-byte little-endian length + message.
std::string FrameSapientMessage(const std::string& message);
// The ids a track's reports carry.
std::string SapientObjectId(const SapientOptions& options, TrackId track);
std::string SapientReportId(const SapientOptions& options, UtcNs time, FrameIndex frame,
                            TrackId track);

}  // namespace skywatch::c2
