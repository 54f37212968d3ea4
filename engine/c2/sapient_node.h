#pragma once
// The SAPIENT (BSI Flex 335 v2.0) messages of a live sensor node besides
// its DetectionReports (docs/c2.md "Live SAPIENT"): Registration,
// StatusReport, Alert and TaskAck out, RegistrationAck and Task in, and the
// TCP stream's framing (4-byte little-endian length, then the message).
// Every function returns one serialised, unframed SapientMessage.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/c2/c2_stream.h"
#include "engine/c2/c2_track.h"
#include "engine/c2/sapient_encoder.h"
#include "engine/c2/utc_time.h"
#include "engine/geo/site_frame.h"

namespace skywatch::c2 {

inline constexpr const char* kSapientIcdVersion = "BSI Flex 335 v2.0";
inline constexpr const char* kSapientMode = "default";
// The requests a Task may make of a fixed camera array (answered ACCEPTED).
inline constexpr const char* kSapientRequests = "Registration, Status";

// A camera node, its heartbeat period, each camera's health as a status
// field, its one permanent mode with what its DetectionReports carry
// (WGS84 location, ENU velocity in m/s, the classes, track_info "track_id")
// and the task it accepts (a request for a Registration or a StatusReport).
std::string EncodeSapientRegistration(const SapientOptions& options, UtcNs now);

// The health the StatusReport says: OK when every camera is ok, ERROR when
// none is, WARNING otherwise; `changed` gives INFO_NEW, else INFO_UNCHANGED.
enum class SapientSystem { kOk, kWarning, kError };
SapientSystem SapientSystemOf(const std::vector<C2CameraHealth>& cameras);
std::string EncodeSapientStatus(const SapientOptions& options, const geo::SiteFrame& site,
                                UtcNs now, std::int64_t serial,
                                const std::vector<C2CameraHealth>& cameras, bool changed);

// An alert of a zone rule: its location the track's at the alert (when
// known), linked to the track's object id.
std::string EncodeSapientAlert(const SapientOptions& options, const geo::SiteFrame& site, UtcNs now,
                               const C2Alert& alert, const C2Track* track);

std::string EncodeSapientTaskAck(const SapientOptions& options, UtcNs now,
                                 const std::string& task_id, bool accepted,
                                 const std::string& reason);

// What the peer sent, as far as the node acts on it.
struct SapientIncoming {
  enum class Kind { kRegistrationAck, kTask, kOther, kUnreadable };
  Kind kind = Kind::kOther;
  std::string content;  // kOther: the oneof's name (e.g. "alert_ack", "error")
  // kRegistrationAck
  bool accepted = false;
  std::vector<std::string> reasons;
  // kTask
  std::string task_id;
  std::optional<std::string> request;  // command.request; none: another command
  std::string command;                 // the command's name, for a rejection
  std::string control;                 // "start", "stop", "pause", "" (unspecified)
};
SapientIncoming DecodeSapientIncoming(std::string_view message);

// Splits a byte stream into messages (4-byte little-endian length prefix).
class SapientDeframer {
 public:
  static constexpr std::uint32_t kMaxMessage = 1024 * 1024;  // Apex's default limit
  void Append(std::string_view bytes);
  // The next whole message, or none yet. A length above kMaxMessage is a
  // broken stream: error() says so and the buffer is dropped.
  std::optional<std::string> Next();
  void Reset() { buffer_.clear(); }
  const std::string& error() const { return error_; }

 private:
  std::string buffer_;
  std::string error_;
};

}  // namespace skywatch::c2
