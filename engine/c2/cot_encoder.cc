#include "engine/c2/cot_encoder.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/geo/geo_track.h"

namespace skywatch::c2 {
namespace {

// Receivers read "9999999.0" as "unknown" (node-cot's README example).
constexpr double kUnknownError = 9999999.0;

bool ValidUidPrefix(const std::string& p) {
  if (p.empty() || p.size() > 64) return false;
  for (char c : p) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

void CotOptions::Check() const {
  if (std::string("fhupansjk").find(affiliation) == std::string::npos || affiliation == '\0')
    throw std::invalid_argument("affiliation: must be one of f h u p a n s j k");
  if (!ValidUidPrefix(uid_prefix))
    throw std::invalid_argument("uid_prefix: 1 to 64 letters, digits, '-', '_' or '.'");
  if (!(stale_s > 0 && stale_s <= 3600))
    throw std::invalid_argument("stale_s: must be in (0, 3600]");
}

std::string CotType(const CotOptions& o, const C2Track& track) {
  std::string type = std::string("a-") + o.affiliation + "-A";
  if (track.target_class == TargetClass::kDrone) type += "-M-H-Q";
  return type;
}

std::string EncodeCotEvent(const CotOptions& o, const geo::SiteFrame& site, UtcNs time,
                           const C2Track& track) {
  const geo::GeoTrackState g =
      geo::ToGeoTrackState(site, track.position, track.velocity, track.covariance);
  const double ce = g.covariance_enu ? geo::CircularErrorM(*g.covariance_enu) : kUnknownError;
  const double le = g.covariance_enu ? geo::VerticalErrorM(*g.covariance_enu) : kUnknownError;
  const std::string now = FormatUtcIso8601Ms(time);
  const std::string stale = FormatUtcIso8601Ms(UtcAt(time, o.stale_s));
  const std::string id = std::to_string(track.id);
  std::string remarks = "skywatch camera-array track " + id;
  if (track.target_class) {
    char score[32] = "";
    if (std::isfinite(track.class_score))
      std::snprintf(score, sizeof score, " p=%.2f", track.class_score);
    remarks += std::string("; class ") + TargetClassName(*track.target_class) + score;
  }
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>"
                "<event version=\"2.0\" uid=\"%s-track-%s\" type=\"%s\" how=\"m-f\" time=\"%s\" "
                "start=\"%s\" stale=\"%s\">"
                "<point lat=\"%.9f\" lon=\"%.9f\" hae=\"%.3f\" ce=\"%.2f\" le=\"%.2f\"/>"
                "<detail><track course=\"%.2f\" speed=\"%.3f\"/><contact callsign=\"%s-%s\"/>"
                "<remarks>%s</remarks></detail></event>",
                o.uid_prefix.c_str(), id.c_str(), CotType(o, track).c_str(), now.c_str(),
                now.c_str(), stale.c_str(), g.position.lat_deg, g.position.lon_deg,
                g.position.alt_m, ce, le, geo::CourseDeg(g.velocity_enu),
                geo::GroundSpeed(g.velocity_enu), o.uid_prefix.c_str(), id.c_str(),
                remarks.c_str());
  return buf;
}

}  // namespace skywatch::c2
