#pragma once
// The demo site's camera images. The demo runs the simulator in observation
// mode (no images), so for the console the same scenario and seed are
// rendered again with every camera scaled down to the display size
// (ScaledCamera), on a thread of their own at CameraImageOptions::rate_hz,
// each time at the frame the pipeline has reached. At 256 px this costs a
// small fraction of rendering the full frames (docs/server.md).
#include <cstdint>
#include <functional>

#include "engine/core/stoppable_thread.h"
#include "engine/display/camera_images.h"
#include "engine/events/events.h"
#include "engine/sim/scenario.h"

namespace skywatch::display {

// `scenario` with every camera scaled so its longer side is max_side.
sim::Scenario DisplayScenario(const sim::Scenario& scenario, int max_side);

class SimulatedImageFeed {
 public:
  // Each rendered frame of camera c (rig order) at rig time t, frame k, with
  // the camera's full size (the pixels candidates are in): the demo's
  // evidence ring buffers (engine/evidence).
  using FrameCallback = std::function<void(int camera, double t, FrameIndex k, const cv::Mat& image,
                                           int source_width, int source_height)>;
  // `current_t` is the rig time (s) of the newest frame set the pipeline
  // published; each tick renders the simulator's frame at that time.
  SimulatedImageFeed(events::EventBus& bus, const sim::Scenario& scenario, std::uint64_t seed,
                     std::function<double()> current_t, CameraImageOptions options = {},
                     FrameCallback on_frame = {});
  // The destructor stops and joins the thread.

 private:
  void Run(sim::Scenario scenario, std::uint64_t seed, const StopSignal& stop);

  events::EventBus& bus_;
  std::function<double()> current_t_;
  CameraImageOptions options_;
  FrameCallback on_frame_;
  std::vector<CameraId> camera_ids_;
  std::vector<std::pair<int, int>> source_sizes_;
  StoppableThread thread_;  // not started at rate 0; last: stops first
};

}  // namespace skywatch::display
