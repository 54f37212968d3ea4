#pragma once
// The recovery console's API (docs/server.md "Recovery"; docs/recovery.md
// "Console"): GET /recovery (viewer), POST /recovery/arm {track_id},
// /recovery/start, /recovery/abort (operator or admin; audit-logged). The
// engine's RecoveryController is commanded through its C++ interface and its
// RecoveryStatus events reach the stream as {"type": "recovery", ...}
// messages (Hub). A site without a recoverable vehicle has no controller:
// GET says "available": false and commands get 503.
#include <boost/beast/http/status.hpp>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "db/store.h"
#include "engine/events/events.h"
#include "server/http/auth.h"

namespace skywatch::guidance {
class RecoveryController;
}

namespace skywatch::server {

// {available, t, armed, track_id, track_usable, phase, reason, position, pad,
//  distance_horizontal_m, distance_vertical_m, command, vehicle,
//  heartbeat_age_s, vehicle_position}; absent where not known
// (docs/openapi.yaml RecoveryStatus).
nlohmann::json RecoveryStatusJson(const events::RecoveryStatus& status, bool available = true);

class RecoveryApi {
 public:
  using Reply = std::pair<boost::beast::http::status, nlohmann::json>;

  explicit RecoveryApi(db::Store& store) : store_(store) {}
  // The controller to command (nullptr: none). It must outlive its use:
  // set nullptr before destroying it.
  void SetController(guidance::RecoveryController* controller);

  Reply Get(const Principal& who);
  Reply Arm(const std::string& body, const Principal& who);
  Reply Start(const Principal& who);
  Reply Abort(const Principal& who);

 private:
  Reply Ok(const Principal& who);  // the status, with may_command for `who`
  Reply Refused(const std::string& action, const std::string& detail,
                boost::beast::http::status status, const std::string& error, const Principal& who);

  db::Store& store_;
  std::mutex mutex_;  // guards controller_ and serialises commands
  guidance::RecoveryController* controller_ = nullptr;
};

}  // namespace skywatch::server
