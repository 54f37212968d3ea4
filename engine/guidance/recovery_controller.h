#pragma once
// The live recovery controller (docs/recovery.md, "Console"): the operator
// picks a track and arms, starts and aborts; every TrackUpdate on the bus
// drives one step of the pure guidance law (guidance.h) on the selected
// track, the command goes to a VehicleLink, and the controller's state goes
// back on the bus as a RecoveryStatus event. Failsafes are guidance's: a lost
// or stale track holds, then aborts; an abort hovers at once.
//
// Thread-safe: TrackUpdates arrive on the publisher's thread, commands on any
// other. Statuses are published outside the controller's lock.
#include <Eigen/Core>
#include <mutex>
#include <optional>
#include <string>

#include "engine/events/events.h"
#include "engine/guidance/guidance.h"
#include "engine/guidance/vehicle_link.h"

namespace skywatch::guidance {

struct RecoveryControllerOptions {
  Eigen::Vector3d pad = Eigen::Vector3d::Zero();  // landing point, world
  double world_y_heading_rad = 0;  // compass heading of world +y (the seed's theta_North^Yw)
  GuidanceOptions guidance;
};

// A refused command: why, and whether it named something that does not exist.
struct CommandRefusal {
  std::string error;
  bool not_found = false;
};

class RecoveryController {
 public:
  // Subscribes to `bus` (TrackUpdate in, RecoveryStatus out). `link` must
  // outlive the controller.
  RecoveryController(events::EventBus& bus, VehicleLink& link, RecoveryControllerOptions options);
  ~RecoveryController();
  RecoveryController(const RecoveryController&) = delete;
  RecoveryController& operator=(const RecoveryController&) = delete;

  // Selects a live track and arms. Refused while guiding (abort first) or
  // for a track that is not in the latest update. After a landing or an
  // abort, arming starts afresh.
  std::optional<CommandRefusal> Arm(TrackId track);
  // Starts guidance on the armed track (the next step aligns). Refused unless
  // armed, idle, the track usable and the vehicle heard with a heading.
  std::optional<CommandRefusal> Start();
  // At any moment: while guiding, aborts and sends a hover set-point at once;
  // otherwise (armed, landed, aborted) disarms. Never refused.
  void Abort();

  events::RecoveryStatus Status() const;
  // One step; what the bus subscription calls for each TrackUpdate.
  void OnTracks(const events::TrackUpdate& update);

 private:
  GuidanceInput InputLocked(TimeNs now) const;
  void StepLocked(const GuidanceInput& input);
  events::RecoveryStatus StatusLocked() const;
  void Publish(events::RecoveryStatus status);

  events::EventBus& bus_;
  VehicleLink& link_;
  RecoveryControllerOptions options_;

  mutable std::mutex mutex_;
  events::TrackUpdate last_update_;          // the latest tracks (for Arm)
  TrackId selected_ = 0;                     // 0: not armed
  std::optional<events::TrackState> track_;  // the selected track in the latest update
  TimeNs track_time_ = 0;                    // its last confirmed (measured) time
  VehicleTelemetry telemetry_;
  bool start_pending_ = false;
  GuidanceState state_;
  GuidanceCommand command_;
  bool land_sent_ = false;
  bool usable_ = false;

  std::mutex publish_mutex_;
  std::optional<events::RecoveryStatus> published_;
  std::optional<events::ScopedSubscription> subscription_;  // last: first to go
};

}  // namespace skywatch::guidance
