#pragma once
// The plain value messages that flow between the pipeline's stages: one
// camera's Frame, and the synchronised FrameSet of all cameras. Cheap to move
// (cv::Mat shares its pixels), stamped with time.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/types.h"

namespace skywatch {

// One image from one camera.
struct Frame {
  int camera = -1;             // index of the source in the pipeline (set by the pipeline)
  std::int64_t frame_id = -1;  // from the source: GigE Vision block id / hardware trigger
                               // count, or the index in a video file or image folder
  TimeNs time = 0;             // capture time on the rig's shared clock
  TimeNs arrival = 0;          // host steady clock when the pipeline got it (latency)
  cv::Mat image;
};

// Bit c set <=> camera c is present. At most kMaxCameras cameras.
using CameraMask = std::uint64_t;
inline constexpr int kMaxCameras = 64;
inline constexpr CameraMask CameraBit(int camera) { return CameraMask{1} << camera; }

// The frames of all cameras that belong to one instant. Cameras that were
// late, dropped the frame or are down are absent (std::nullopt) and their
// bit in `cameras` is clear.
struct FrameSet {
  FrameIndex index = 0;  // frame-id mode: key - first key (gaps = lost sets);
                         // timestamp mode: running count of emitted sets
  TimeNs time = 0;       // earliest capture time among the frames held
  std::int64_t key = 0;  // synchronisation key: unwrapped frame id, or reference time
  std::vector<std::optional<Frame>> frames;  // one slot per camera
  CameraMask cameras = 0;
  TimeNs earliest_arrival = 0;  // host steady clock of the earliest frame (latency origin)

  bool Has(int camera) const { return (cameras & CameraBit(camera)) != 0; }
  int Count() const { return __builtin_popcountll(cameras); }
  int NumCameras() const { return static_cast<int>(frames.size()); }
};

}  // namespace skywatch
