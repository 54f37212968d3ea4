// The built-in demo site of `skywatch serve` (no --config): the simulator's
// `demo` preset as the cameras of the real surveillance pipeline
// (engine/pipeline/surveillance_pipeline.h), live policies, paced at the
// preset's frame rate. By default the cameras and detectors are simulated
// in observation mode (the simulator's 2D candidates: the drones with pixel
// noise and misses, clutter, a bird), which keeps the demo at a few percent
// of a core; synchronisation, association, localisation, tracking and the
// statistics are the production code. TrackUpdate is published every frame
// set (sink thread), HealthUpdate every second from the pipeline's stats.
#include "server/demo_engine.h"

#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

#include "engine/display/candidate_views.h"
#include "engine/display/simulated_images.h"
#include "engine/io/rig_io.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/presets.h"
#include "server/demo_recovery.h"

namespace skywatch::server {
namespace {

class DemoEngine : public RunningEngine {
 public:
  DemoEngine(events::EventBus& bus, double speed)
      : bus_(bus),
        simulated_(WithRecoveryDrone(sim::PresetScenario("demo")), 1),
        candidates_(bus, simulated_.rig()) {
    const sim::Scenario scenario = sim::PresetScenario("demo");
    SurveillanceOptions options;
    options.pipeline = PipelineOptions::Live(SyncMode::kFrameId);
    options.detectors = simulated_.Detectors();
    recovery_ = std::make_unique<DemoRecovery>(bus_, simulated_);
    pipeline_ = std::make_unique<SurveillancePipeline>(
        simulated_.rig(), simulated_.Sources(scenario.frame_rate * speed), options,
        [this](SurveillanceResult& r) {
          candidates_.PublishCandidates(r);
          last_t_ = r.update.t;
          bus_.Publish(std::move(r.update));
        });
    pipeline_->Start();
    // The console's camera images: the scenario rendered small, 2 Hz.
    images_ = std::make_unique<display::SimulatedImageFeed>(bus_, scenario, 1,
                                                            [this] { return last_t_.load(); });
    health_thread_ = std::thread([this] { HealthLoop(); });
  }
  ~DemoEngine() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    health_thread_.join();
    images_.reset();
    pipeline_->Stop();
  }
  guidance::RecoveryController* recovery() override { return &recovery_->controller(); }

 private:
  void HealthLoop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!cv_.wait_for(lock, std::chrono::seconds(1), [this] { return stop_; })) {
      try {
        bus_.Publish(pipeline_->Health(last_t_.load()));
      } catch (const std::exception& e) {
        std::cerr << "skywatch serve: demo engine health: " << e.what() << "\n";
      }
    }
  }

  events::EventBus& bus_;
  SimulatedObservations simulated_;
  std::unique_ptr<DemoRecovery> recovery_;  // the cooperative drone, seen by simulated_
  display::ResultPublisher candidates_;
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<display::SimulatedImageFeed> images_;
  std::atomic<double> last_t_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread health_thread_;
};

}  // namespace

std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus, double speed) {
  return std::make_unique<DemoEngine>(bus, speed);
}

std::string DemoRigJson() { return RigToJson(sim::PresetScenario("demo").rig); }

}  // namespace skywatch::server
