#pragma once
// What one live C2 output says (docs/c2.md "Live outputs"): the messages
// for each frame set, alert and heartbeat tick, and, for a protocol with a
// session (SAPIENT), the messages that open a connection and the answers to
// what the peer sends. Pure: no sockets; the server's output thread carries
// the messages. CoT and ASTERIX are the frame sets' encoder and nothing else.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/c2/c2_encoder.h"
#include "engine/c2/c2_track.h"
#include "engine/c2/utc_time.h"
#include "engine/core/geodetic.h"

namespace skywatch::c2 {

// An alert of the engine's rules (zone entered, predicted entry, loiter).
struct C2Alert {
  std::int64_t id = 0;
  double t = 0;      // rig clock
  std::string kind;  // "zone_entry", "predicted_entry", "loiter"
  TrackId track_id = 0;
  std::string zone;
  std::string message;
};

// A camera's health as the engine reports it ("ok", "stale", "offline", ...).
struct C2CameraHealth {
  std::string id;
  std::string state;
  bool ok() const { return state == "ok"; }
};

class C2Stream {
 public:
  virtual ~C2Stream() = default;
  // A new connection (its first messages: SAPIENT's Registration).
  virtual std::vector<std::string> OnConnected(UtcNs /*now*/) { return {}; }
  // Bytes the peer sent (any piece of its stream): the answers.
  virtual std::vector<std::string> OnReceived(std::string_view /*bytes*/, UtcNs /*now*/) {
    return {};
  }
  // False while the peer may not be sent reports (SAPIENT: before its
  // RegistrationAck); the output counts what it could not send as lost.
  virtual bool ready() const { return true; }
  virtual std::vector<std::string> OnFrame(const C2Frame& frame) = 0;
  virtual std::vector<std::string> OnAlert(const C2Alert& /*alert*/, UtcNs /*now*/) { return {}; }
  // The periodic messages due at `now` (SAPIENT's StatusReport heartbeat).
  virtual std::vector<std::string> OnTick(UtcNs /*now*/,
                                          const std::vector<C2CameraHealth>& /*cameras*/) {
    return {};
  }
  // When OnTick next has something to send (none: never).
  virtual std::optional<UtcNs> next_tick() const { return std::nullopt; }
  // The session's state for /health ("" for a protocol without one).
  virtual std::string session() const { return ""; }
  // What went wrong last on the protocol's side ("" if nothing).
  virtual std::string protocol_error() const { return ""; }
};

// `epoch`: UTC of t = 0 on the rig clock; for SAPIENT also the session's
// start (object ids). Checks the options (std::invalid_argument).
std::unique_ptr<C2Stream> MakeC2Stream(C2Format format, const C2Options& options,
                                       const GeodeticPoint& site, UtcNs epoch);

}  // namespace skywatch::c2
