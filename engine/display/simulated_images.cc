#include "engine/display/simulated_images.h"

#include <algorithm>
#include <cmath>

#include "engine/core/log_line.h"
#include "engine/sim/simulator.h"

namespace skywatch::display {

sim::Scenario DisplayScenario(const sim::Scenario& scenario, int max_side) {
  sim::Scenario out = scenario;
  for (RigCamera& cam : out.rig.cameras) {
    const int longer = std::max(cam.camera.width(), cam.camera.height());
    if (longer > max_side)
      cam.camera = ScaledCamera(cam.camera, static_cast<double>(max_side) / longer);
  }
  return out;
}

SimulatedImageFeed::SimulatedImageFeed(events::EventBus& bus, const sim::Scenario& scenario,
                                       std::uint64_t seed, std::function<double()> current_t,
                                       CameraImageOptions options, FrameCallback on_frame)
    : bus_(bus),
      current_t_(std::move(current_t)),
      options_(options),
      on_frame_(std::move(on_frame)) {
  options_.Check();
  for (const RigCamera& cam : scenario.rig.cameras) {
    camera_ids_.push_back(cam.id);
    source_sizes_.emplace_back(cam.camera.width(), cam.camera.height());
  }
  if (options_.rate_hz <= 0) return;
  thread_.Start([this, display = DisplayScenario(scenario, options_.max_side),
                 seed](const StopSignal& stop) mutable { Run(std::move(display), seed, stop); });
}

void SimulatedImageFeed::Run(sim::Scenario scenario, std::uint64_t seed, const StopSignal& stop) {
  const double frame_rate = scenario.frame_rate;
  sim::Simulator simulator(std::move(scenario), seed);
  const auto period = std::chrono::duration<double>(1.0 / options_.rate_hz);
  while (!stop.WaitFor(period)) {
    try {
      const auto k = static_cast<FrameIndex>(std::floor(current_t_() * frame_rate + 1e-6));
      if (k >= simulator.next_frame()) {
        while (simulator.next_frame() < k) simulator.Skip();
        const double t = simulator.FrameTime(simulator.next_frame());
        std::vector<cv::Mat> images;
        simulator.Render(&images);
        for (std::size_t c = 0; c < images.size() && c < camera_ids_.size(); ++c) {
          bus_.Publish(EncodeCameraImage(camera_ids_[c], images[c], t, k, options_,
                                         source_sizes_[c].first, source_sizes_[c].second));
          if (on_frame_)
            on_frame_(static_cast<int>(c), t, k, images[c], source_sizes_[c].first,
                      source_sizes_[c].second);
        }
      }
    } catch (const std::exception& e) {
      LogLine("skywatch: demo camera images: ", e.what());
    }
  }
}

}  // namespace skywatch::display
