// The built-in demo site of `skywatch serve` (no --config): the simulator's
// `demo` preset as the cameras of the real surveillance pipeline
// (engine/pipeline/surveillance_pipeline.h), live policies, paced at the
// preset's frame rate. By default the cameras and detectors are simulated
// in observation mode (the simulator's 2D candidates: the drones with pixel
// noise and misses, clutter, a bird), which keeps the demo at a few percent
// of a core; synchronisation, association, localisation, tracking and the
// statistics are the production code. TrackUpdate is published every frame
// set (sink thread), HealthUpdate at once and then every second from the
// pipeline's stats (server/app/health_publisher.h).
#include "server/app/demo_engine.h"

#include "engine/display/simulated_images.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/io/rig_io.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/presets.h"
#include "server/app/demo_recovery.h"
#include "server/app/health_publisher.h"
#include "server/app/result_publisher.h"

namespace skywatch::server {
namespace {

class DemoEngine : public RunningEngine {
 public:
  DemoEngine(events::EventBus& bus, double speed, const evidence::EvidenceOptions& evidence_options)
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
    // The evidence of alerts (engine/evidence): the demo has no full-size
    // frames, so its ring buffers keep the console's renders (by default
    // every one: DefaultEvidenceSettings).
    std::vector<CameraId> ids;
    for (const RigCamera& cam : simulated_.rig().cameras) ids.push_back(cam.id);
    evidence_ = std::make_unique<evidence::EvidenceRecorder>(bus_, ids, evidence_options);
    // The console's camera images: the scenario rendered small, 2 Hz.
    display::CameraImageOptions image_options;
    images_ = std::make_unique<display::SimulatedImageFeed>(
        bus_, scenario, 1, [this] { return last_t_.load(); }, image_options,
        [this](int c, double t, FrameIndex k, const cv::Mat& image, int w, int h) {
          evidence_->AddFrame(c, t, k, image, w, h);
        });
    health_ = std::make_unique<HealthPublisher>(
        bus_, [this] { return pipeline_->Health(last_t_.load()); }, "demo engine health");
  }
  ~DemoEngine() override {
    health_.reset();
    images_.reset();
    // The pipeline's sink publishes to the bus the recorder listens on: it
    // stops before the recorder goes (ASan: a use-after-free in
    // TrackBoxes::Add when the recorder went first).
    pipeline_->Stop();
    evidence_.reset();
  }
  guidance::RecoveryController* recovery() override { return &recovery_->controller(); }

 private:
  events::EventBus& bus_;
  SimulatedObservations simulated_;
  std::unique_ptr<DemoRecovery> recovery_;  // the cooperative drone, seen by simulated_
  ResultPublisher candidates_;
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<evidence::EvidenceRecorder> evidence_;
  std::unique_ptr<display::SimulatedImageFeed> images_;
  std::atomic<double> last_t_{0};
  std::unique_ptr<HealthPublisher> health_;
};

}  // namespace

std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus, double speed,
                                               const evidence::EvidenceOptions& evidence) {
  return std::make_unique<DemoEngine>(bus, speed, evidence);
}

std::string DemoRigJson() { return RigToJson(sim::PresetScenario("demo").rig); }

}  // namespace skywatch::server
