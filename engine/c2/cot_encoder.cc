#include "engine/c2/cot_encoder.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "engine/geo/geo_track.h"

namespace skywatch::c2 {
namespace {

// Receivers read "9999999.0" as "unknown" (node-cot's README example).
constexpr double kUnknownError = 9999999.0;

// Fixed-point text of a finite number (std::to_chars: several times faster
// than printf, and locale-free); "0" for anything else.
void AppendFixed(std::string& out, double v, int decimals) {
  char buf[512];  // any finite double in fixed notation (up to 309 digits + decimals)
  if (!std::isfinite(v)) v = 0;
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  out.append(buf, r.ec == std::errc() ? r.ptr : buf);
}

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
  const std::string id = std::to_string(track.id);
  std::string x;
  x.reserve(640);
  x += "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?><event version=\"2.0\" uid=\"";
  x += o.uid_prefix + "-track-" + id + "\" type=\"" + CotType(o, track) + "\" how=\"m-f\" time=\"";
  x += now + "\" start=\"" + now + "\" stale=\"" + FormatUtcIso8601Ms(UtcAt(time, o.stale_s));
  x += "\"><point lat=\"";
  AppendFixed(x, g.position.lat_deg, 9);
  x += "\" lon=\"";
  AppendFixed(x, g.position.lon_deg, 9);
  x += "\" hae=\"";
  AppendFixed(x, g.position.alt_m, 3);
  x += "\" ce=\"";
  AppendFixed(x, ce, 2);
  x += "\" le=\"";
  AppendFixed(x, le, 2);
  x += "\"/><detail><track course=\"";
  AppendFixed(x, geo::CourseDeg(g.velocity_enu), 2);
  x += "\" speed=\"";
  AppendFixed(x, geo::GroundSpeed(g.velocity_enu), 3);
  x += "\"/><contact callsign=\"" + o.uid_prefix + "-" + id +
       "\"/><remarks>skywatch camera-array track ";
  x += id;
  if (track.target_class) {
    x += std::string("; class ") + TargetClassName(*track.target_class);
    if (std::isfinite(track.class_score)) {
      x += " p=";
      AppendFixed(x, track.class_score, 2);
    }
  }
  x += "</remarks></detail></event>";
  return x;
}

}  // namespace skywatch::c2
