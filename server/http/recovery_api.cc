#include "server/http/recovery_api.h"

#include <chrono>

#include "engine/core/error.h"
#include "engine/guidance/recovery_controller.h"
#include "engine/io/json_text.h"

namespace skywatch::server {

using boost::beast::http::status;
using nlohmann::json;

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

json Vector(const std::array<double, 3>& v) { return json::array({v[0], v[1], v[2]}); }

}  // namespace

json RecoveryStatusJson(const events::RecoveryStatus& s, bool available) {
  json j = {{"available", available},
            {"t", s.t},
            {"armed", s.armed},
            {"track_usable", s.track_usable},
            {"phase", s.phase.empty() ? std::string("idle") : s.phase},
            {"reason", s.reason},
            {"pad", Vector(s.pad)},
            {"command",
             {{"velocity", Vector(s.command_velocity)},
              {"yaw_rate_rps", s.command_yaw_rate_rps},
              {"land_sent", s.land_sent}}},
            {"vehicle", s.vehicle}};
  // What is not known is absent (docs/openapi.yaml RecoveryStatus).
  if (s.armed) j["track_id"] = s.track_id;
  if (s.has_position) {
    j["position"] = Vector(s.position);
    j["distance_horizontal_m"] = s.distance_horizontal_m;
    j["distance_vertical_m"] = s.distance_vertical_m;
  }
  if (s.heartbeat_age_s >= 0) j["heartbeat_age_s"] = s.heartbeat_age_s;
  if (s.has_vehicle_position) j["vehicle_position"] = Vector(s.vehicle_position);
  return j;
}

void RecoveryApi::SetController(guidance::RecoveryController* controller) {
  std::lock_guard<std::mutex> lock(mutex_);
  controller_ = controller;
}

RecoveryApi::Reply RecoveryApi::Get(const Principal& who) {
  std::lock_guard<std::mutex> lock(mutex_);
  return Ok(who);
}

RecoveryApi::Reply RecoveryApi::Ok(const Principal& who) {
  json j = controller_ == nullptr ? RecoveryStatusJson({}, false)
                                  : RecoveryStatusJson(controller_->Status());
  j["may_command"] =
      controller_ != nullptr && static_cast<int>(who.role) >= static_cast<int>(Role::kOperator);
  return {status::ok, j};
}

RecoveryApi::Reply RecoveryApi::Refused(const std::string& action, const std::string& detail,
                                        status code, const std::string& error,
                                        const Principal& who) {
  store_.Audit(who.name, action, (detail.empty() ? "" : detail + " ") + "refused: " + error,
               WallNow());
  return {code, {{"error", error}}};
}

RecoveryApi::Reply RecoveryApi::Arm(const std::string& body, const Principal& who) {
  const json request = ParseJson(body, "request body");
  if (!request.is_object()) throw InputError("request body: expected an object {\"track_id\": N}");
  for (const auto& [key, value] : request.items()) {
    if (key != "track_id") throw InputError("request body: unknown field '" + key + "'");
  }
  if (!request.contains("track_id") || !request["track_id"].is_number_integer() ||
      request["track_id"].get<std::int64_t>() < 1) {
    throw InputError("request body: track_id: expected a track id (integer >= 1)");
  }
  const auto track = request["track_id"].get<std::int64_t>();
  const std::string detail = "track " + std::to_string(track);
  std::lock_guard<std::mutex> lock(mutex_);
  if (controller_ == nullptr)
    return Refused("recovery.arm", detail, status::service_unavailable,
                   "no recoverable vehicle on this site", who);
  if (const auto refusal = controller_->Arm(track))
    return Refused("recovery.arm", detail,
                   refusal->not_found ? status::not_found : status::conflict, refusal->error, who);
  store_.Audit(who.name, "recovery.arm", detail, WallNow());
  return Ok(who);
}

RecoveryApi::Reply RecoveryApi::Start(const Principal& who) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (controller_ == nullptr)
    return Refused("recovery.start", "", status::service_unavailable,
                   "no recoverable vehicle on this site", who);
  const auto before = controller_->Status();
  const std::string detail = "track " + std::to_string(before.track_id);
  if (const auto refusal = controller_->Start())
    return Refused("recovery.start", detail, status::conflict, refusal->error, who);
  store_.Audit(who.name, "recovery.start", detail, WallNow());
  return Ok(who);
}

RecoveryApi::Reply RecoveryApi::Abort(const Principal& who) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (controller_ == nullptr)
    return Refused("recovery.abort", "", status::service_unavailable,
                   "no recoverable vehicle on this site", who);
  const auto before = controller_->Status();
  controller_->Abort();
  store_.Audit(who.name, "recovery.abort",
               "track " + std::to_string(before.track_id) + " in phase " + before.phase, WallNow());
  return Ok(who);
}

}  // namespace skywatch::server
