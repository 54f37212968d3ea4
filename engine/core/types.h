#pragma once
// Small value types shared by every module.
#include <cstdint>
#include <string>

namespace skywatch {

using CameraId = std::string;     // as written in the rig file, e.g. "cam1"
using FrameIndex = std::int64_t;  // index of a synchronised frame set
using TrackId = std::int64_t;

// Time inside the engine: int64 nanoseconds on the rig's shared clock.
using TimeNs = std::int64_t;
inline constexpr TimeNs SecondsToNs(double s) {
  return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}
inline constexpr double NsToSeconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }

}  // namespace skywatch
