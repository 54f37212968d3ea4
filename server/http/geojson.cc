#include "server/http/geojson.h"

#include <Eigen/Core>
#include <cmath>

#include "engine/core/target_class.h"
#include "engine/geo/geo_track.h"

namespace skywatch::server {
namespace {

Eigen::Vector3d Vec(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// GeoJSON numbers: 1e-9 deg is 0.1 mm, enough for any track.
double Round(double v, double scale) { return std::round(v * scale) / scale; }

nlohmann::json Feature(const events::TrackState& track, const geo::SiteFrame& site) {
  const Eigen::Matrix3d covariance =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(track.covariance.data());
  const geo::GeoTrackState g =
      geo::ToGeoTrackState(site, Vec(track.position), Vec(track.velocity), covariance);
  nlohmann::json properties = {
      {"id", track.id},
      {"t", track.t},
      {"state", track.state},
      {"class", TargetClassName(track.target_class)},
      {"class_score", track.class_score},
      {"position_site", track.position},
      {"velocity_enu", {g.velocity_enu.x(), g.velocity_enu.y(), g.velocity_enu.z()}},
      {"course_deg", geo::CourseDeg(g.velocity_enu)},
      {"speed_mps", geo::GroundSpeed(g.velocity_enu)},
      {"horizontal_error_m", geo::CircularErrorM(*g.covariance_enu)},
      {"vertical_error_m", geo::VerticalErrorM(*g.covariance_enu)}};
  return {{"type", "Feature"},
          {"id", track.id},
          {"geometry",
           {{"type", "Point"},
            {"coordinates",
             {Round(g.position.lon_deg, 1e9), Round(g.position.lat_deg, 1e9),
              Round(g.position.alt_m, 1e4)}}}},
          {"properties", std::move(properties)}};
}

}  // namespace

nlohmann::json GeodeticJson(const GeodeticPoint& point) {
  return {{"lat_deg", point.lat_deg}, {"lon_deg", point.lon_deg}, {"alt_m", point.alt_m}};
}

nlohmann::json TracksGeoJson(const events::TrackUpdate& update, const geo::SiteFrame& site) {
  nlohmann::json features = nlohmann::json::array();
  for (const events::TrackState& track : update.tracks) features.push_back(Feature(track, site));
  // Foreign members (RFC 7946 section 6.1): the update's time and frame and
  // the site origin the coordinates were computed from.
  return {{"type", "FeatureCollection"},
          {"t", update.t},
          {"frame", update.frame},
          {"site", GeodeticJson(site.origin())},
          {"features", std::move(features)}};
}

}  // namespace skywatch::server
