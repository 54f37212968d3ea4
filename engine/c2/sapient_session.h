#pragma once
// A live SAPIENT sensor node's side of one TCP connection (docs/c2.md "Live
// SAPIENT"): on connect a Registration; reports only after the peer's
// RegistrationAck accepted it; then a StatusReport every heartbeat with
// each camera's health (INFO_NEW when it changed), a DetectionReport per
// track of each frame set (the export's encoder), an Alert per zone
// alert, and a TaskAck for every Task (a request for a Registration or a
// StatusReport is accepted and answered; anything else is rejected with a
// reason). Messages are returned framed, ready for the stream.
#include <map>
#include <string>
#include <vector>

#include "engine/c2/c2_stream.h"
#include "engine/c2/sapient_node.h"

namespace skywatch::c2 {

class SapientSession : public C2Stream {
 public:
  SapientSession(const C2Options& options, const GeodeticPoint& site, UtcNs epoch);

  std::vector<std::string> OnConnected(UtcNs now) override;
  std::vector<std::string> OnReceived(std::string_view bytes, UtcNs now) override;
  bool ready() const override { return state_ == State::kRegistered; }
  std::vector<std::string> OnFrame(const C2Frame& frame) override;
  std::vector<std::string> OnAlert(const C2Alert& alert, UtcNs now) override;
  std::vector<std::string> OnTick(UtcNs now, const std::vector<C2CameraHealth>& cameras) override;
  std::optional<UtcNs> next_tick() const override;
  std::string session() const override;
  std::string protocol_error() const override { return error_; }

 private:
  enum class State { kIdle, kAwaitingAck, kRegistered, kRejected };
  std::string Status(UtcNs now, bool force_new);
  std::vector<std::string> AnswerTask(const SapientIncoming& task, UtcNs now);
  std::string Alert(const C2Alert& alert, UtcNs now) const;

  SapientOptions options_;
  C2Encoder detections_;
  geo::SiteFrame site_;
  UtcNs epoch_;
  State state_ = State::kIdle;
  SapientDeframer deframer_;
  std::string error_;
  std::vector<C2CameraHealth> cameras_;
  std::vector<C2CameraHealth> reported_;  // at the last INFO_NEW of this connection
  bool reported_any_ = false;
  std::int64_t serial_ = 0;
  UtcNs next_status_ = 0;
  std::map<TrackId, C2Track> last_tracks_;  // of the last frame set (alerts' locations)
  std::vector<C2Alert> waiting_alerts_;     // for a track the next frame set starts
};

}  // namespace skywatch::c2
