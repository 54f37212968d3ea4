#include "engine/c2/sapient_session.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace skywatch::c2 {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool SameHealth(const std::vector<C2CameraHealth>& a, const std::vector<C2CameraHealth>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const C2CameraHealth& x, const C2CameraHealth& y) {
                      return x.id == y.id && x.ok() == y.ok();
                    });
}

C2Options WithSession(C2Options options, UtcNs epoch) {
  options.sapient.session_start = epoch;
  return options;
}

}  // namespace

SapientSession::SapientSession(const C2Options& options, const GeodeticPoint& site, UtcNs epoch)
    : options_(WithSession(options, epoch).sapient),
      detections_(C2Format::kSapient, WithSession(options, epoch), site, epoch),
      site_(site),
      epoch_(epoch) {
  for (const std::string& id : options_.cameras) cameras_.push_back({id, "unknown"});
}

std::vector<std::string> SapientSession::OnConnected(UtcNs now) {
  state_ = State::kAwaitingAck;
  deframer_.Reset();
  reported_any_ = false;
  return {FrameSapientMessage(EncodeSapientRegistration(options_, now))};
}

std::vector<std::string> SapientSession::OnReceived(std::string_view bytes, UtcNs now) {
  std::vector<std::string> out;
  deframer_.Append(bytes);
  while (auto message = deframer_.Next()) {
    const SapientIncoming in = DecodeSapientIncoming(*message);
    switch (in.kind) {
      case SapientIncoming::Kind::kRegistrationAck:
        if (in.accepted) {
          state_ = State::kRegistered;
          out.push_back(Status(now, true));  // the first report: INFO_NEW
        } else {
          state_ = State::kRejected;
          error_ = "registration rejected";
          for (const std::string& r : in.reasons) error_ += (r == in.reasons[0] ? ": " : "; ") + r;
        }
        break;
      case SapientIncoming::Kind::kTask:
        for (std::string& m : AnswerTask(in, now)) out.push_back(std::move(m));
        break;
      case SapientIncoming::Kind::kUnreadable:
        error_ = "the peer sent a message that is no SapientMessage (" +
                 std::to_string(message->size()) + " bytes)";
        break;
      case SapientIncoming::Kind::kOther:
        break;  // alert_ack, error, ...: nothing to do
    }
  }
  if (!deframer_.error().empty()) error_ = deframer_.error();
  return out;
}

std::vector<std::string> SapientSession::AnswerTask(const SapientIncoming& task, UtcNs now) {
  const auto ack = [&](bool accepted, const std::string& reason) {
    return FrameSapientMessage(EncodeSapientTaskAck(options_, now, task.task_id, accepted, reason));
  };
  if (!task.request) {
    return {ack(false, std::string("a fixed camera array takes no ") + task.command +
                           " command; it accepts request: " + kSapientRequests)};
  }
  if (task.control == "stop" || task.control == "pause") {
    return {ack(false, "control " + task.control + ": the node runs one permanent mode")};
  }
  const std::string request = Lower(*task.request);
  if (request == "registration") {
    return {ack(true, ""), FrameSapientMessage(EncodeSapientRegistration(options_, now))};
  }
  if (request == "status") {
    if (!ready()) return {ack(false, "not registered yet")};
    return {ack(true, ""), Status(now, true)};
  }
  return {ack(false, "request \"" + *task.request + "\" is not supported; the node accepts " +
                         kSapientRequests)};
}

std::string SapientSession::Status(UtcNs now, bool force_new) {
  const bool changed = force_new || !reported_any_ || !SameHealth(cameras_, reported_);
  if (changed) {
    reported_ = cameras_;
    reported_any_ = true;
  }
  next_status_ = UtcAt(now, options_.heartbeat_s);
  return FrameSapientMessage(
      EncodeSapientStatus(options_, site_, now, serial_++, cameras_, changed));
}

std::vector<std::string> SapientSession::OnFrame(const C2Frame& frame) {
  last_tracks_.clear();
  for (const C2Track& t : frame.tracks) last_tracks_[t.id] = t;
  if (!ready()) {
    waiting_alerts_.clear();
    return {};
  }
  std::vector<std::string> out = detections_.Encode(frame);
  // Alerts raised on this frame set for a track it starts (the rules hear
  // the update before the outputs do): now with the track's location.
  for (const C2Alert& alert : waiting_alerts_) out.push_back(Alert(alert, UtcAt(epoch_, frame.t)));
  waiting_alerts_.clear();
  return out;
}

std::vector<std::string> SapientSession::OnAlert(const C2Alert& alert, UtcNs now) {
  if (!ready()) return {};
  if (last_tracks_.count(alert.track_id) == 0) {
    waiting_alerts_.push_back(alert);  // sent with the next frame set
    return {};
  }
  return {Alert(alert, now)};
}

std::string SapientSession::Alert(const C2Alert& alert, UtcNs now) const {
  const auto track = last_tracks_.find(alert.track_id);
  return FrameSapientMessage(EncodeSapientAlert(
      options_, site_, now, alert, track == last_tracks_.end() ? nullptr : &track->second));
}

std::vector<std::string> SapientSession::OnTick(UtcNs now,
                                                const std::vector<C2CameraHealth>& cameras) {
  if (!cameras.empty()) cameras_ = cameras;
  if (!ready() || now < next_status_) return {};
  return {Status(now, false)};
}

std::optional<UtcNs> SapientSession::next_tick() const {
  if (!ready()) return std::nullopt;
  return next_status_;
}

std::string SapientSession::session() const {
  switch (state_) {
    case State::kIdle:
      return "not connected";
    case State::kAwaitingAck:
      return "awaiting registration ack";
    case State::kRegistered:
      return "registered";
    case State::kRejected:
      break;
  }
  return "registration rejected";
}

}  // namespace skywatch::c2
