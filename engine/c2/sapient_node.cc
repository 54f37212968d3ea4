#include "engine/c2/sapient_node.h"

#include <google/protobuf/stubs/logging.h>

#include <algorithm>

#include "engine/c2/sapient_pb.h"
#include "engine/c2/ulid.h"

namespace skywatch::c2 {
namespace {

using Reg = pb::Registration;

pb::SapientMessage Envelope(const SapientOptions& o, UtcNs now) {
  pb::SapientMessage m;
  SetSapientTimestamp(now, m.mutable_timestamp());
  m.set_node_id(o.node_id);
  return m;
}

std::string Ulid(const SapientOptions& o, UtcNs now, const std::string& what) {
  const std::string key = o.node_id + "/" + std::to_string(o.session_start) + "/" + what;
  return MakeUlid(SapientUnixMs(now), HashIdentity(key, 31), HashIdentity(key, 32));
}

void Seconds(double value, Reg::Duration* d) {
  d->set_units(Reg::TIME_UNITS_SECONDS);
  d->set_value(static_cast<float>(value));
}

void WgsLocationType(Reg::LocationType* t) {
  t->set_location_units(pb::LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M);
  t->set_location_datum(pb::LOCATION_DATUM_WGS84_E);
}

// The classes sapient_encoder.cc reports (Dstl's taxonomy; docs/c2.md).
void DeclareClasses(Reg::DetectionDefinition* d) {
  auto* classes = d->add_detection_class_definition();
  classes->set_confidence_definition(Reg::CONFIDENCE_DEFINITION_SINGLE_CLASS);
  auto* air = classes->add_class_definition();
  air->set_type("Air Vehicle");
  air->set_units("probability (0-1)");
  auto* uav = air->add_sub_class();
  uav->set_type("UAV Rotary Wing");
  uav->set_units("probability (0-1)");
  uav->set_level(1);
  for (const char* type : {"Animal", "Unknown"}) {
    auto* c = classes->add_class_definition();
    c->set_type(type);
    c->set_units("probability (0-1)");
  }
}

std::string CameraField(const std::string& camera) { return "camera " + camera; }

}  // namespace

std::string EncodeSapientRegistration(const SapientOptions& o, UtcNs now) {
  pb::SapientMessage m = Envelope(o, now);
  Reg* r = m.mutable_registration();
  auto* node = r->add_node_definition();
  node->set_node_type(Reg::NODE_TYPE_CAMERA);
  node->add_node_sub_type("panoramic fisheye camera array (triangulating)");
  r->set_icd_version(kSapientIcdVersion);
  r->set_name("Skywatch panoramic camera array");
  r->set_short_name("Skywatch");
  const auto capability = [&](const char* category, const char* type, const std::string& value,
                              const char* units) {
    auto* c = r->add_capabilities();
    c->set_category(category);
    c->set_type(type);
    c->set_value(value);
    c->set_units(units);
  };
  capability("Camera", "Cameras", std::to_string(o.cameras.size()), "count");
  capability("Tracking", "Localisation", "3D triangulation, WGS84", "");
  auto* status = r->mutable_status_definition();
  Seconds(o.heartbeat_s, status->mutable_status_interval());
  WgsLocationType(status->mutable_location_definition());
  for (const std::string& camera : o.cameras) {
    auto* field = status->add_status_report();
    field->set_category(Reg::STATUS_REPORT_CATEGORY_SENSOR);
    field->set_type(CameraField(camera));
    field->set_units("ok, lost");
    field->set_on_change(false);  // every heartbeat carries it
  }
  auto* mode = r->add_mode_definition();
  mode->set_mode_name(kSapientMode);
  mode->set_mode_type(Reg::MODE_TYPE_PERMANENT);
  mode->set_mode_description("continuous all-sky detection and tracking");
  Seconds(0, mode->mutable_settle_time());
  mode->set_scan_type(Reg::SCAN_TYPE_FIXED);
  mode->set_tracking_type(Reg::TRACKING_TYPE_TRACK);
  auto* detection = mode->add_detection_definition();
  WgsLocationType(detection->mutable_location_type());
  auto* track_id = detection->add_detection_report();
  track_id->set_category(Reg::DETECTION_REPORT_CATEGORY_TRACK);
  track_id->set_type("track_id");
  track_id->set_units("integer, the node's track number");
  DeclareClasses(detection);
  auto* velocity = detection->mutable_velocity_type();
  velocity->mutable_enu_velocity_units()->set_east_north_rate_units(pb::SPEED_UNITS_MS);
  velocity->mutable_enu_velocity_units()->set_up_rate_units(pb::SPEED_UNITS_MS);
  velocity->set_location_datum(pb::LOCATION_DATUM_WGS84_E);
  auto* task = mode->mutable_task();
  task->set_concurrent_tasks(1);
  auto* request = task->add_command();
  request->set_type(Reg::COMMAND_TYPE_REQUEST);
  request->set_units(kSapientRequests);
  Seconds(0, request->mutable_completion_time());
  auto* config = r->add_config_data();
  config->set_manufacturer("Skywatch");
  config->set_model("Skywatch panoramic camera array");
  return m.SerializeAsString();
}

SapientSystem SapientSystemOf(const std::vector<C2CameraHealth>& cameras) {
  const auto ok =
      std::count_if(cameras.begin(), cameras.end(), [](const C2CameraHealth& c) { return c.ok(); });
  if (ok == static_cast<std::ptrdiff_t>(cameras.size())) return SapientSystem::kOk;
  return ok == 0 ? SapientSystem::kError : SapientSystem::kWarning;
}

std::string EncodeSapientStatus(const SapientOptions& o, const geo::SiteFrame& site, UtcNs now,
                                std::int64_t serial, const std::vector<C2CameraHealth>& cameras,
                                bool changed) {
  pb::SapientMessage m = Envelope(o, now);
  pb::StatusReport* s = m.mutable_status_report();
  s->set_report_id(Ulid(o, now, "status/" + std::to_string(serial)));
  switch (SapientSystemOf(cameras)) {
    case SapientSystem::kOk:
      s->set_system(pb::StatusReport::SYSTEM_OK);
      break;
    case SapientSystem::kWarning:
      s->set_system(pb::StatusReport::SYSTEM_WARNING);
      break;
    case SapientSystem::kError:
      s->set_system(pb::StatusReport::SYSTEM_ERROR);
      break;
  }
  s->set_info(changed ? pb::StatusReport::INFO_NEW : pb::StatusReport::INFO_UNCHANGED);
  s->set_mode(kSapientMode);
  SetSapientLocation(geo::GeoTrackState{site.origin(), {}, std::nullopt},
                     s->mutable_node_location());
  for (const C2CameraHealth& c : cameras) {
    auto* status = s->add_status();
    if (c.ok()) {
      status->set_status_level(pb::StatusReport::STATUS_LEVEL_INFORMATION_STATUS);
      status->set_status_type(pb::StatusReport::STATUS_TYPE_OTHER);
      status->set_status_value(CameraField(c.id) + ": ok");
    } else {
      status->set_status_level(pb::StatusReport::STATUS_LEVEL_WARNING_STATUS);
      status->set_status_type(pb::StatusReport::STATUS_TYPE_INTERNAL_FAULT);
      status->set_status_value(CameraField(c.id) + ": lost (" + c.state + ")");
    }
  }
  return m.SerializeAsString();
}

std::string EncodeSapientAlert(const SapientOptions& o, const geo::SiteFrame& site, UtcNs now,
                               const C2Alert& alert, const C2Track* track) {
  pb::SapientMessage m = Envelope(o, now);
  pb::Alert* a = m.mutable_alert();
  a->set_alert_id(Ulid(o, now, "alert/" + std::to_string(alert.id)));
  const bool entered = alert.kind == "zone_entry" || alert.kind == "loiter";
  a->set_alert_type(entered ? pb::Alert::ALERT_TYPE_WARNING : pb::Alert::ALERT_TYPE_INFORMATION);
  a->set_status(pb::Alert::ALERT_STATUS_ACTIVE);
  a->set_description(alert.message.empty() ? alert.kind + " " + alert.zone : alert.message);
  if (track != nullptr) {
    SetSapientLocation(
        geo::ToGeoTrackState(site, track->position, track->velocity, track->covariance),
        a->mutable_location());
  }
  a->set_priority(alert.kind == "zone_entry" ? pb::Alert::DISCRETE_PRIORITY_HIGH
                                             : pb::Alert::DISCRETE_PRIORITY_MEDIUM);
  auto* detection = a->add_associated_detection();
  SetSapientTimestamp(now, detection->mutable_timestamp());
  detection->set_node_id(o.node_id);
  detection->set_object_id(SapientObjectId(o, alert.track_id));
  a->set_additional_information("kind=" + alert.kind + " zone=" + alert.zone +
                                " track_id=" + std::to_string(alert.track_id));
  return m.SerializeAsString();
}

std::string EncodeSapientTaskAck(const SapientOptions& o, UtcNs now, const std::string& task_id,
                                 bool accepted, const std::string& reason) {
  pb::SapientMessage m = Envelope(o, now);
  pb::TaskAck* a = m.mutable_task_ack();
  a->set_task_id(task_id);
  a->set_task_status(accepted ? pb::TaskAck::TASK_STATUS_ACCEPTED
                              : pb::TaskAck::TASK_STATUS_REJECTED);
  if (!reason.empty()) a->add_reason(reason);
  return m.SerializeAsString();
}

SapientIncoming DecodeSapientIncoming(std::string_view bytes) {
  SapientIncoming in;
  pb::SapientMessage m;
  // A peer's bytes are not ours to log: libprotobuf would print a line per
  // string field with invalid UTF-8 (the fuzzer's peer made 73 000 in a
  // minute); such a message is unreadable, counted by the session instead.
  const google::protobuf::LogSilencer quiet;
  if (!m.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    in.kind = SapientIncoming::Kind::kUnreadable;
    return in;
  }
  switch (m.content_case()) {
    case pb::SapientMessage::kRegistrationAck:
      in.kind = SapientIncoming::Kind::kRegistrationAck;
      in.accepted = m.registration_ack().acceptance();
      in.reasons.assign(m.registration_ack().ack_response_reason().begin(),
                        m.registration_ack().ack_response_reason().end());
      return in;
    case pb::SapientMessage::kTask: {
      in.kind = SapientIncoming::Kind::kTask;
      const pb::Task& t = m.task();
      in.task_id = t.task_id();
      switch (t.control()) {
        case pb::Task::CONTROL_START:
          in.control = "start";
          break;
        case pb::Task::CONTROL_STOP:
          in.control = "stop";
          break;
        case pb::Task::CONTROL_PAUSE:
          in.control = "pause";
          break;
        default:
          break;
      }
      const pb::Task::Command& c = t.command();
      switch (c.command_case()) {
        case pb::Task::Command::kRequest:
          in.request = c.request();
          in.command = "request";
          break;
        case pb::Task::Command::kDetectionThreshold:
          in.command = "detection_threshold";
          break;
        case pb::Task::Command::kDetectionReportRate:
          in.command = "detection_report_rate";
          break;
        case pb::Task::Command::kClassificationThreshold:
          in.command = "classification_threshold";
          break;
        case pb::Task::Command::kModeChange:
          in.command = "mode_change";
          break;
        default:
          in.command = t.has_command() ? "a command this node does not know (look_at, move_to, ...)"
                                       : "no command";
          break;
      }
      return in;
    }
    default:
      in.content = m.content_case() == pb::SapientMessage::CONTENT_NOT_SET
                       ? "nothing"
                       : m.GetDescriptor()->FindFieldByNumber(m.content_case())->name();
      return in;
  }
}

void SapientDeframer::Append(std::string_view bytes) { buffer_.append(bytes); }

std::optional<std::string> SapientDeframer::Next() {
  if (buffer_.size() < 4) return std::nullopt;
  std::uint32_t n = 0;
  for (int i = 0; i < 4; ++i)
    n |= static_cast<std::uint32_t>(static_cast<unsigned char>(buffer_[i])) << (8 * i);
  if (n > kMaxMessage) {
    error_ = "the peer announced a message of " + std::to_string(n) +
             " bytes (more than 1 MiB): stream dropped";
    buffer_.clear();
    return std::nullopt;
  }
  if (buffer_.size() < 4 + static_cast<std::size_t>(n)) return std::nullopt;
  std::string message = buffer_.substr(4, n);
  buffer_.erase(0, 4 + static_cast<std::size_t>(n));
  return message;
}

}  // namespace skywatch::c2
