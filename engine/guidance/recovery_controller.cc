#include "engine/guidance/recovery_controller.h"

#include <cmath>

#include "engine/guidance/frames.h"

namespace skywatch::guidance {
namespace {

bool Guiding(Phase phase) {
  return phase != Phase::kIdle && phase != Phase::kLanded && phase != Phase::kAbort;
}

std::array<double, 3> Array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

bool SameStatus(const events::RecoveryStatus& a, const events::RecoveryStatus& b) {
  return a.armed == b.armed && a.track_id == b.track_id && a.track_usable == b.track_usable &&
         a.phase == b.phase && a.reason == b.reason && a.has_position == b.has_position &&
         a.position == b.position && a.command_velocity == b.command_velocity &&
         a.command_yaw_rate_rps == b.command_yaw_rate_rps && a.land_sent == b.land_sent &&
         (a.heartbeat_age_s < 0) == (b.heartbeat_age_s < 0);
}

}  // namespace

RecoveryController::RecoveryController(events::EventBus& bus, VehicleLink& link,
                                       RecoveryControllerOptions options)
    : bus_(bus), link_(link), options_(std::move(options)) {
  options_.guidance.Check();
  subscription_.emplace(bus_, [this](const events::Event& event) {
    if (const auto* update = std::get_if<events::TrackUpdate>(&event)) OnTracks(*update);
  });
}

RecoveryController::~RecoveryController() { subscription_.reset(); }

GuidanceInput RecoveryController::InputLocked(TimeNs now) const {
  GuidanceInput in;
  in.now = now;
  in.pad = options_.pad;
  if (track_) {
    in.has_track = true;
    in.track_time = track_time_;
    in.position = Eigen::Vector3d(track_->position[0], track_->position[1], track_->position[2]);
    in.velocity = Eigen::Vector3d(track_->velocity[0], track_->velocity[1], track_->velocity[2]);
    in.position_covariance =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(track_->covariance.data());
  }
  if (telemetry_.has_heading)
    in.yaw_rad = YawFromCompass(telemetry_.compass_heading_rad, options_.world_y_heading_rad);
  // Guidance's clock is the rig's; the link only knows how long ago it heard
  // the vehicle. A vehicle never heard has no heartbeat (Start refuses).
  if (telemetry_.heartbeat_age_s >= 0)
    in.last_heartbeat = std::max<TimeNs>(1, now - SecondsToNs(telemetry_.heartbeat_age_s));
  in.landed = telemetry_.landed;
  return in;
}

void RecoveryController::StepLocked(const GuidanceInput& input) {
  std::string why;
  usable_ = TrackUsable(input, options_.guidance, &why);
  const GuidanceStep step = Step(state_, input, options_.guidance);
  state_ = step.state;
  command_ = step.command;
  land_sent_ = land_sent_ || command_.land;
  link_.Send(input.now, command_);
}

void RecoveryController::OnTracks(const events::TrackUpdate& update) {
  events::RecoveryStatus status;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const TimeNs now = SecondsToNs(update.t);
    last_update_ = update;
    telemetry_ = link_.Telemetry();
    track_.reset();
    if (selected_ != 0) {
      for (const auto& t : update.tracks) {
        if (t.id != selected_) continue;
        track_ = t;
        // A coasting track is a prediction: its measurement time stays the
        // last confirmed one, so guidance sees it go stale.
        if (t.state == "confirmed") track_time_ = now;
      }
      GuidanceInput in = InputLocked(now);
      in.operator_start = start_pending_;
      start_pending_ = false;
      StepLocked(in);
    }
    status = StatusLocked();
  }
  Publish(std::move(status));
}

std::optional<CommandRefusal> RecoveryController::Arm(TrackId track) {
  events::RecoveryStatus status;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Guiding(state_.phase))
      return CommandRefusal{"guidance is running (phase " + std::string(PhaseName(state_.phase)) +
                            "): abort first"};
    const events::TrackState* found = nullptr;
    for (const auto& t : last_update_.tracks) found = t.id == track ? &t : found;
    if (found == nullptr)
      return CommandRefusal{"no live track " + std::to_string(track), /*not_found=*/true};
    selected_ = track;
    track_ = *found;
    track_time_ = found->state == "confirmed" ? SecondsToNs(last_update_.t) : 0;
    state_ = GuidanceState{};
    state_.reason = "armed on track " + std::to_string(track);
    command_ = GuidanceCommand{};
    land_sent_ = false;
    start_pending_ = false;
    std::string why;
    usable_ = TrackUsable(InputLocked(SecondsToNs(last_update_.t)), options_.guidance, &why);
    status = StatusLocked();
  }
  Publish(std::move(status));
  return std::nullopt;
}

std::optional<CommandRefusal> RecoveryController::Start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (selected_ == 0) return CommandRefusal{"not armed: arm a track first"};
  if (state_.phase != Phase::kIdle)
    return CommandRefusal{"cannot start in phase " + std::string(PhaseName(state_.phase)) +
                          (Guiding(state_.phase) ? "" : ": arm again first")};
  if (telemetry_.heartbeat_age_s < 0 ||
      telemetry_.heartbeat_age_s > options_.guidance.link_timeout_s)
    return CommandRefusal{"no heartbeat from the vehicle (" + link_.Name() + ")"};
  if (!telemetry_.has_heading)
    return CommandRefusal{"the vehicle reports no heading (" + link_.Name() + ")"};
  std::string why;
  if (!TrackUsable(InputLocked(SecondsToNs(last_update_.t)), options_.guidance, &why))
    return CommandRefusal{"cannot start: " + why};
  start_pending_ = true;
  return std::nullopt;
}

void RecoveryController::Abort() {
  events::RecoveryStatus status;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Guiding(state_.phase)) {
      // Hover now, not at the next frame set: one step at the last step's time.
      GuidanceInput in = InputLocked(state_.last_step);
      in.operator_abort = true;
      StepLocked(in);
    } else {
      selected_ = 0;
      track_.reset();
      start_pending_ = false;
      state_ = GuidanceState{};
      state_.reason = "disarmed by the operator";
      command_ = GuidanceCommand{};
      land_sent_ = false;
    }
    status = StatusLocked();
  }
  Publish(std::move(status));
}

events::RecoveryStatus RecoveryController::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return StatusLocked();
}

events::RecoveryStatus RecoveryController::StatusLocked() const {
  events::RecoveryStatus s;
  s.t = last_update_.t;
  s.armed = selected_ != 0;
  s.track_id = selected_;
  s.track_usable = selected_ != 0 && usable_;
  s.phase = PhaseName(state_.phase);
  s.reason = state_.reason;
  s.pad = Array(options_.pad);
  if (track_) {
    s.has_position = true;
    s.position = track_->position;
    s.distance_horizontal_m =
        std::hypot(track_->position[0] - options_.pad.x(), track_->position[1] - options_.pad.y());
    s.distance_vertical_m = track_->position[2] - options_.pad.z();
  }
  s.command_velocity = Array(command_.velocity_world);
  s.command_yaw_rate_rps = command_.yaw_rate_rps;
  s.land_sent = land_sent_;
  s.vehicle = link_.Name();
  s.heartbeat_age_s = telemetry_.heartbeat_age_s;
  s.has_vehicle_position = telemetry_.has_position;
  s.vehicle_position = Array(telemetry_.position);
  return s;
}

void RecoveryController::Publish(events::RecoveryStatus status) {
  std::lock_guard<std::mutex> lock(publish_mutex_);
  if (published_ && SameStatus(*published_, status)) return;
  published_ = status;
  bus_.Publish(std::move(status));
}

}  // namespace skywatch::guidance
