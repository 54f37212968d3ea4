#include "server/app/demo_calibration.h"

#include <map>
#include <memory>
#include <mutex>

#include "engine/core/error.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"
#include "server/wizard/calibration_boards.h"

namespace skywatch::server {

namespace {

// Renders frame sets on demand; each set is kept until every chosen camera
// has taken its image (the spot extraction reads the cameras round-robin, so
// at most a set or two are held).
class FlightRenderer {
 public:
  FlightRenderer(const sim::Scenario& scenario, std::uint64_t seed, std::vector<int> cameras)
      : sim_(scenario, seed), cameras_(std::move(cameras)), frames_(scenario.NumFrames()) {}

  GrabResult Take(int slot, std::int64_t k) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (k >= frames_) return GrabResult::End();
    while (sets_.find(k) == sets_.end()) {
      Held held;
      const FrameIndex index = sim_.next_frame();
      sim_.Render(&held.images);
      held.remaining = static_cast<int>(cameras_.size());
      sets_[index] = std::move(held);
    }
    Held& held = sets_[k];
    Frame f;
    f.frame_id = k;
    f.time = SecondsToNs(sim_.FrameTime(k));
    f.image = held.images[cameras_[slot]];
    if (--held.remaining == 0) sets_.erase(k);
    return GrabResult::Of(std::move(f));
  }
  std::int64_t frames() const { return frames_; }

 private:
  struct Held {
    std::vector<cv::Mat> images;
    int remaining = 0;
  };
  std::mutex mutex_;
  sim::Simulator sim_;
  std::vector<int> cameras_;  // rig indices of the chosen cameras
  std::int64_t frames_;
  std::map<std::int64_t, Held> sets_;
};

}  // namespace

ChessboardSpec DemoChessboard() { return {9, 6, 0.05}; }

sim::Scenario DemoFlightScenario(const DemoFlightOptions& options) {
  sim::Scenario s = sim::PresetScenario("calibration-flight");
  s.frame_rate = options.frame_rate;
  s.duration_s = options.duration_s;
  return s;
}

CalibrationSite DemoCalibrationSite(const DemoFlightOptions& options) {
  const sim::Scenario scenario = DemoFlightScenario(options);
  CalibrationSite site;
  site.description = "demo site: simulated calibration-flight (" +
                     std::to_string(static_cast<int>(options.frame_rate)) + " fps x " +
                     std::to_string(static_cast<int>(options.duration_s)) + " s)";
  site.cameras = scenario.rig;
  site.target_correspondences = options.target_correspondences;
  const std::uint64_t seed = options.seed;
  const Rig truth = scenario.rig;
  const int views = options.board_views;
  site.demo_boards = [truth, views](const CameraId& id) {
    const int i = truth.IndexOf(id);
    if (i < 0) throw InputError("the simulated site has no camera '" + id + "'");
    return DemoBoardImages(truth.cameras[i].camera, DemoChessboard(), views);
  };
  site.open_flight = [scenario, seed](const std::vector<CameraId>& ids) {
    std::vector<int> indices;
    for (const CameraId& id : ids) {
      const int i = scenario.rig.IndexOf(id);
      if (i < 0) throw InputError("the simulated flight has no camera '" + id + "'");
      indices.push_back(i);
    }
    auto renderer = std::make_shared<FlightRenderer>(scenario, seed, indices);
    std::vector<LampSpotSource> sources;
    for (std::size_t slot = 0; slot < ids.size(); ++slot) {
      auto next = std::make_shared<std::int64_t>(0);
      CallbackSourceOptions o;
      o.name = "simulated " + ids[slot];
      auto grab = [renderer, slot, next](std::chrono::milliseconds) {
        GrabResult g = renderer->Take(static_cast<int>(slot), *next);
        if (g.status == GrabStatus::kFrame) ++*next;
        return g;
      };
      sources.push_back({ids[slot], std::make_unique<CallbackSource>(grab, o), renderer->frames()});
    }
    return sources;
  };
  return site;
}

}  // namespace skywatch::server
