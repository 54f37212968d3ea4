#pragma once
// The live tracks as GeoJSON (RFC 7946; docs/c2.md "GeoJSON"): a
// FeatureCollection with one Point feature per track, coordinates
// [longitude, latitude, height above the WGS84 ellipsoid] (degrees,
// degrees, metres) and the track's fields as properties, plus what the C2
// formats derive: the site-frame position, the East-North-Up velocity at
// the target, course, ground speed and the 1-sigma horizontal/vertical
// errors from the covariance (rotated into ENU at the target).
#include <nlohmann/json.hpp>

#include "engine/events/events.h"
#include "engine/geo/site_frame.h"

namespace skywatch::server {

// {lat_deg, lon_deg, alt_m}: a site origin as the rig's `site` spells it.
nlohmann::json GeodeticJson(const GeodeticPoint& point);

nlohmann::json TracksGeoJson(const events::TrackUpdate& update, const geo::SiteFrame& site);

}  // namespace skywatch::server
