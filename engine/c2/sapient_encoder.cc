#include "engine/c2/sapient_encoder.h"

#include <cstdio>
#include <stdexcept>

#include "engine/c2/sapient_pb.h"
#include "engine/c2/ulid.h"
#include "engine/geo/geo_track.h"

namespace skywatch::c2 {
namespace {

// Our classes in the standard's taxonomy (Dstl's test harness; docs/c2.md).
void AddClassification(const C2Track& track, pb::DetectionReport* report) {
  if (!track.target_class) return;
  auto* c = report->add_classification();
  const bool scored = std::isfinite(track.class_score);
  switch (*track.target_class) {
    case TargetClass::kDrone: {
      c->set_type("Air Vehicle");
      auto* sub = c->add_sub_class();
      sub->set_type("UAV Rotary Wing");
      sub->set_level(1);
      if (scored) sub->set_confidence(static_cast<float>(track.class_score));
      break;
    }
    case TargetClass::kAircraft:
      c->set_type("Air Vehicle");
      break;
    case TargetClass::kBird:
      c->set_type("Animal");
      break;
    case TargetClass::kUnknown:
      c->set_type("Unknown");
      break;
  }
  if (scored) c->set_confidence(static_cast<float>(track.class_score));
}

}  // namespace

void SetSapientTimestamp(UtcNs time, google::protobuf::Timestamp* out) {
  const std::int64_t seconds = time >= 0 ? time / 1000000000 : -((-time + 999999999) / 1000000000);
  out->set_seconds(seconds);
  out->set_nanos(static_cast<std::int32_t>(time - seconds * 1000000000));
}

void SetSapientLocation(const geo::GeoTrackState& g, pb::Location* l) {
  l->set_x(g.position.lon_deg);
  l->set_y(g.position.lat_deg);
  l->set_z(g.position.alt_m);
  if (g.covariance_enu) {
    // Errors in the coordinates' own units: degrees for x/y, metres for z.
    const geo::MetresPerDegree mpd = geo::MetresPerDegreeAt(g.position);
    const Eigen::Matrix3d& c = *g.covariance_enu;
    l->set_x_error(std::sqrt(std::max(0.0, c(0, 0))) / mpd.lon);
    l->set_y_error(std::sqrt(std::max(0.0, c(1, 1))) / mpd.lat);
    l->set_z_error(std::sqrt(std::max(0.0, c(2, 2))));
  }
  l->set_coordinate_system(pb::LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M);
  l->set_datum(pb::LOCATION_DATUM_WGS84_E);
}

std::uint64_t SapientUnixMs(UtcNs t) { return t > 0 ? static_cast<std::uint64_t>(t / 1000000) : 0; }

void SapientOptions::Check() const {
  if (!IsLowerCaseUuidV4(node_id))
    throw std::invalid_argument("node_id: must be a lower-case version-4 UUID, e.g. " +
                                UuidV4FromSeed("example"));
  if (!(heartbeat_s >= 0.1 && heartbeat_s <= 3600))
    throw std::invalid_argument("heartbeat_s: must be in [0.1, 3600]");
}

std::string DefaultSapientNodeId(const GeodeticPoint& site) {
  char seed[128];
  std::snprintf(seed, sizeof seed, "skywatch site %.9f %.9f %.3f", site.lat_deg, site.lon_deg,
                site.alt_m);
  return UuidV4FromSeed(seed);
}

std::string SapientObjectId(const SapientOptions& o, TrackId track) {
  const std::string key = o.node_id + "/track/" + std::to_string(track);
  return MakeUlid(SapientUnixMs(o.session_start), HashIdentity(key, 11), HashIdentity(key, 12));
}

std::string SapientReportId(const SapientOptions& o, UtcNs time, FrameIndex frame, TrackId track) {
  const std::string key = o.node_id + "/" + std::to_string(o.session_start) + "/frame/" +
                          std::to_string(frame) + "/track/" + std::to_string(track);
  return MakeUlid(SapientUnixMs(time), HashIdentity(key, 21), HashIdentity(key, 22));
}

std::string EncodeSapientDetection(const SapientOptions& o, const geo::SiteFrame& site, UtcNs time,
                                   FrameIndex frame, const C2Track& track) {
  const geo::GeoTrackState g =
      geo::ToGeoTrackState(site, track.position, track.velocity, track.covariance);
  pb::SapientMessage m;
  SetSapientTimestamp(time, m.mutable_timestamp());
  m.set_node_id(o.node_id);
  pb::DetectionReport* r = m.mutable_detection_report();
  r->set_report_id(SapientReportId(o, time, frame, track.id));
  r->set_object_id(SapientObjectId(o, track.id));
  // The track's number, declared in the Registration (track_info "track_id").
  auto* info = r->add_track_info();
  info->set_type("track_id");
  info->set_value(std::to_string(track.id));
  SetSapientLocation(g, r->mutable_location());
  AddClassification(track, r);
  pb::ENUVelocity* v = r->mutable_enu_velocity();
  v->set_east_rate(g.velocity_enu.x());
  v->set_north_rate(g.velocity_enu.y());
  v->set_up_rate(g.velocity_enu.z());
  return m.SerializeAsString();
}

std::string FrameSapientMessage(const std::string& message) {
  const auto n = static_cast<std::uint32_t>(message.size());
  std::string out;
  out.reserve(4 + message.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  out += message;
  return out;
}

}  // namespace skywatch::c2
