// The built-in demo site of `skywatch serve` (no --config): the simulator's
// `demo` preset in observation mode (simulated 2D candidates per camera: the
// drones with pixel noise and misses, clutter, a bird), run in real time
// through the real association/localisation and tracking stages, publishing
// TrackUpdate every frame set and HealthUpdate every second. What is
// simulated is the cameras and the detector; everything after it is the
// production code.
#include "server/demo_engine.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <thread>

#include "engine/io/rig_io.h"
#include "engine/localization/localizer.h"
#include "engine/sim/presets.h"
#include "engine/sim/rng.h"
#include "engine/sim/simulator.h"
#include "engine/tracking/tracker.h"

namespace skywatch::server {
namespace {

using Clock = std::chrono::steady_clock;

// Mean and 99th percentile of one stage over the last health period.
class Timing {
 public:
  void Add(double ms) { samples_.push_back(ms); }
  events::StageTiming Take(const std::string& stage) {
    events::StageTiming t{stage, 0.0, 0.0};
    if (!samples_.empty()) {
      double sum = 0;
      for (double v : samples_) sum += v;
      t.mean_ms = sum / samples_.size();
      std::sort(samples_.begin(), samples_.end());
      t.p99_ms = samples_[static_cast<std::size_t>(0.99 * (samples_.size() - 1))];
    }
    samples_.clear();
    return t;
  }

 private:
  std::vector<double> samples_;
};

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class DemoEngine : public RunningEngine {
 public:
  explicit DemoEngine(events::EventBus& bus) : bus_(bus), thread_([this] { Run(); }) {}
  ~DemoEngine() override {
    stop_ = true;
    thread_.join();
  }

 private:
  void Run() {
    try {
      Loop();
    } catch (const std::exception& e) {
      std::cerr << "skywatch serve: demo engine stopped: " << e.what() << "\n";
    }
  }

  void Loop() {
    const sim::Scenario scenario = sim::PresetScenario("demo");
    sim::Simulator simulator(scenario, 1);
    sim::Rng rng(1, 7);
    const Rig& rig = simulator.rig();
    LocalizerOptions lopt;
    const Localizer localizer(rig, lopt);
    Tracker tracker;
    const double dt = 1.0 / simulator.frame_rate();
    auto next = Clock::now();
    auto last_health = Clock::now();
    Timing t_sim, t_loc, t_trk;
    int sets = 0;
    while (!stop_) {
      const auto t0 = Clock::now();
      const sim::FrameTruth truth = simulator.Skip();
      const auto obs = sim::ObservationsForFrame(scenario, truth, &rng);
      FrameCandidates cands;
      cands.frame = truth.frame;
      cands.time = SecondsToNs(truth.t);
      cands.pixels.resize(rig.cameras.size());
      for (const auto& o : obs) {
        const int c = rig.IndexOf(o.camera);
        if (c >= 0) cands.pixels[c].emplace_back(o.x, o.y);
      }
      const auto t1 = Clock::now();
      const auto points = localizer.Localize(cands);
      const auto t2 = Clock::now();
      const auto tracks = tracker.Update(cands.frame, cands.time, points);
      const auto t3 = Clock::now();
      t_sim.Add(Ms(t1 - t0));
      t_loc.Add(Ms(t2 - t1));
      t_trk.Add(Ms(t3 - t2));
      events::TrackUpdate update;
      update.t = truth.t;
      update.frame = truth.frame;
      for (const auto& s : tracks) {
        events::TrackState e;
        e.id = s.id;
        e.t = truth.t;
        for (int i = 0; i < 3; ++i) {
          e.position[i] = s.position[i];
          e.velocity[i] = s.velocity[i];
          for (int j = 0; j < 3; ++j) e.covariance[3 * i + j] = s.position_covariance(i, j);
        }
        e.state = TrackStatusName(s.status);
        update.tracks.push_back(std::move(e));
      }
      bus_.Publish(update);
      ++sets;
      if (Clock::now() - last_health >= std::chrono::seconds(1)) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - last_health).count();
        events::HealthUpdate h;
        h.t = truth.t;
        h.fps = sets / elapsed;
        for (const auto& rc : rig.cameras) h.cameras.push_back({rc.id, "ok", h.fps, 0, 0.0});
        h.stages = {t_sim.Take("simulated detection"), t_loc.Take("associate+localise"),
                    t_trk.Take("track")};
        bus_.Publish(h);
        sets = 0;
        last_health = Clock::now();
      }
      next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
      std::this_thread::sleep_until(next);
    }
  }

  events::EventBus& bus_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus) {
  return std::make_unique<DemoEngine>(bus);
}

std::string DemoRigJson() { return RigToJson(sim::PresetScenario("demo").rig); }

}  // namespace skywatch::server
