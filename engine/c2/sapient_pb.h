#pragma once
// Internal to engine/c2: helpers on the generated SAPIENT protobuf types.
#include "engine/c2/sapient_v2.pb.h"
#include "engine/c2/utc_time.h"
#include "engine/geo/geo_track.h"

namespace skywatch::c2 {

namespace pb = sapient_msg::bsi_flex_335_v2_0;

// google.protobuf.Timestamp of `time` (seconds towards the past, nanos >= 0).
void SetSapientTimestamp(UtcNs time, google::protobuf::Timestamp* out);
std::uint64_t SapientUnixMs(UtcNs time);
// x longitude, y latitude (deg), z height above the ellipsoid, LAT_LNG_DEG_M,
// WGS84_E; errors (docs/c2.md) when the covariance is known.
void SetSapientLocation(const geo::GeoTrackState& state, pb::Location* out);

}  // namespace skywatch::c2
