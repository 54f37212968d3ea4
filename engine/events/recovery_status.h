#pragma once
// The recovery controller's state (engine/guidance/recovery_controller.h), an
// Event of events.h: published when it changes, i.e. every guidance step
// while a track is armed, and on every operator command.
#include <array>
#include <string>

#include "engine/core/types.h"

namespace skywatch::events {

struct RecoveryStatus {
  double t = 0;                      // rig seconds of the latest track update
  bool armed = false;                // a track is selected
  TrackId track_id = 0;              // the selected track; 0: none
  bool track_usable = false;         // the selected track is live, fresh and certain
  std::string phase;                 // guidance::PhaseName: "idle", "align", ..., "landed", "abort"
  std::string reason;                // why the last transition happened (hold, abort, refusal)
  bool has_position = false;         // position and distances are valid
  std::array<double, 3> position{};  // the selected track, world, metres
  std::array<double, 3> pad{};       // the landing point, world
  double distance_horizontal_m = 0;  // UAV to pad, horizontal
  double distance_vertical_m = 0;    // height above the pad
  std::array<double, 3> command_velocity{};  // last command, world, m/s (z up)
  double command_yaw_rate_rps = 0;           // FRD: clockwise positive
  bool land_sent = false;                    // the land command has gone out
  std::string vehicle;                // the vehicle link: "simulated", "mavlink udp:HOST:PORT"
  double heartbeat_age_s = -1;        // since the vehicle's last heartbeat; < 0: never heard
  bool has_vehicle_position = false;  // the vehicle reports its own position
  std::array<double, 3> vehicle_position{};  // that report (informational; guidance uses the track)
};

}  // namespace skywatch::events
