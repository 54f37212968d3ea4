#pragma once
// The lamp's spots in a set of cameras' frame sources (video files, image
// folders, the simulator, live cameras): one SpotExtractor per camera, the
// sources read round-robin one frame each, so progress is per "frame set"
// and the last spot of every camera can be shown live. `skywatch calibrate
// spots` and the server's calibration wizard both call this.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "engine/calibration/spot_extractor.h"
#include "engine/capture/frame_source.h"
#include "engine/core/observation.h"

namespace skywatch {

struct LampSpotSource {
  CameraId camera;
  std::unique_ptr<FrameSource> source;  // opened and closed by ExtractLampSpots
  std::int64_t expected_frames = 0;     // for the progress fraction; 0: unknown
};

struct CameraSpotProgress {
  CameraId camera;
  std::int64_t frames = 0;  // frames read so far
  int spots = 0;            // frames with the lamp found
  std::optional<Observation2d> last_spot;
  bool ended = false;
};

struct SpotExtractionProgress {
  std::vector<CameraSpotProgress> cameras;  // source order
  double fraction = 0;                      // frames read / expected (0 if unknown), 1 at the end
  std::vector<Observation2d> new_spots;     // found since the previous call
};
using SpotProgressFn = std::function<void(const SpotExtractionProgress&)>;

struct SpotExtractionOptions {
  SpotExtractorOptions extractor;
  SpotProgressFn progress;                    // optional; called on the calling thread
  int progress_every = 10;                    // frame sets between progress calls
  const std::atomic<bool>* cancel = nullptr;  // set: stop after the current frame set
  // A source that times out this often in a row counts as ended.
  std::chrono::milliseconds grab_timeout{2000};
  int max_timeouts = 5;
  void Check() const;  // throws std::invalid_argument naming the field
};

struct SpotExtractionResult {
  std::vector<Observation2d> spots;  // sorted by frame (stable: source order within one)
  std::vector<CameraSpotProgress> cameras;
  bool cancelled = false;
};

// Reads every source to its end (or until cancelled). Observation2d::frame is
// the source's frame id, `t` its time in seconds. Throws InputError if a
// source cannot be opened or delivers no frame at all (naming it and its
// camera).
SpotExtractionResult ExtractLampSpots(std::vector<LampSpotSource>& sources,
                                      const SpotExtractionOptions& options = {});

}  // namespace skywatch
