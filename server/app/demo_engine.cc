// The built-in demo site of `skywatch serve`: the simulator's `demo` preset
// (four fisheye cameras, three drones, a bird, clouds) plus the recovery
// demo's cooperative drone (server/app/demo_recovery.h) as the cameras of
// the real surveillance pipeline (engine/pipeline/surveillance_pipeline.h),
// live policies, paced at the preset's frame rate. Two kinds of cameras
// (DemoCameras):
//
// * kRendered (serve --demo-cameras rendered): each frame set is rendered when the array's
//   trigger reaches it (SimulatedVideo) and the site runs as one with
//   cameras does (server/app/frame_engine.h): the production detector and
//   classifier per camera, the console's images and the evidence rings from
//   the frames. Only the sky is simulated.
// * kSimulated (the default): observation mode. The simulator's 2D candidates (the drones
//   with pixel noise and misses, clutter, the bird) stand for the cameras
//   and detectors, which keeps the demo at a few percent of a core (tests);
//   the console's images are the same scenario rendered again small
//   (engine/display/simulated_images.h). Synchronisation, association,
//   localisation, tracking and the statistics are the production code.
//
// TrackUpdate is published every frame set (sink thread), HealthUpdate at
// once and then every second from the pipeline's stats.
#include "server/app/demo_engine.h"

#include "engine/display/simulated_images.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/io/rig_io.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/presets.h"
#include "server/app/demo_recovery.h"
#include "server/app/frame_engine.h"
#include "server/app/health_publisher.h"
#include "server/app/result_publisher.h"

namespace skywatch::server {
namespace {

constexpr std::uint64_t kSeed = 1;

sim::Scenario DemoScenario() { return WithRecoveryDrone(sim::PresetScenario("demo")); }

evidence::EvidenceOptions EvidenceOf(const DemoEngineOptions& o) {
  return o.evidence ? *o.evidence
                    : DefaultEvidenceSettings(o.cameras == DemoCameras::kSimulated).recorder;
}

class RenderedDemo : public RunningEngine {
 public:
  RenderedDemo(events::EventBus& bus, const DemoEngineOptions& o)
      : video_(DemoScenario(), kSeed), recovery_(bus, video_.rig(), kRenderedEdgeMarginRad) {
    video_.SetExternalUav(kRecoveryDroneId, recovery_.Flight());
    FrameEngineSettings settings;
    settings.pipeline = PipelineOptions::Live(SyncMode::kFrameId);
    settings.detector = o.detector;
    settings.images_rate_hz = o.images_rate_hz;
    settings.evidence = EvidenceOf(o);
    frames_ = std::make_unique<FrameEngine>(
        bus, std::make_shared<const Rig>(video_.rig()),
        video_.Sources(sim::PresetScenario("demo").frame_rate * o.speed), settings);
  }
  guidance::RecoveryController* recovery() override { return &recovery_.controller(); }

 private:
  SimulatedVideo video_;
  DemoRecovery recovery_;  // the cooperative drone, rendered where it flies
  std::unique_ptr<FrameEngine> frames_;
};

class SimulatedDemo : public RunningEngine {
 public:
  SimulatedDemo(events::EventBus& bus, const DemoEngineOptions& o)
      : bus_(bus),
        simulated_(DemoScenario(), kSeed),
        recovery_(bus, simulated_.rig(), 0.0),
        publisher_(bus, simulated_.rig()) {
    simulated_.SetExternalUav(kRecoveryDroneId, recovery_.Flight());
    const sim::Scenario scenario = sim::PresetScenario("demo");
    SurveillanceOptions options;
    options.pipeline = PipelineOptions::Live(SyncMode::kFrameId);
    options.detectors = simulated_.Detectors();
    pipeline_ = std::make_unique<SurveillancePipeline>(
        simulated_.rig(), simulated_.Sources(scenario.frame_rate * o.speed), options,
        [this](SurveillanceResult& r) { publisher_(r); });
    pipeline_->Start();
    // The evidence of alerts (engine/evidence): no full-size frames, so the
    // ring buffers keep the console's renders (by default every one:
    // DefaultEvidenceSettings).
    evidence_ = std::make_unique<evidence::EvidenceRecorder>(bus_, RigCameraIds(simulated_.rig()),
                                                             EvidenceOf(o));
    // The console's camera images: the scenario rendered small.
    display::CameraImageOptions image_options;
    image_options.rate_hz = o.images_rate_hz;
    images_ = std::make_unique<display::SimulatedImageFeed>(
        bus_, scenario, kSeed, [this] { return publisher_.last_t(); }, image_options,
        [this](int c, double t, FrameIndex k, const cv::Mat& image, int w, int h) {
          evidence_->AddFrame(c, t, k, image, w, h);
        });
    health_ = std::make_unique<HealthPublisher>(
        bus_, [this] { return pipeline_->Health(publisher_.last_t()); }, "demo engine health");
  }
  ~SimulatedDemo() override {
    health_.reset();
    images_.reset();
    // The pipeline's sink publishes to the bus the recorder listens on: it
    // stops before the recorder goes (ASan: a use-after-free in
    // TrackBoxes::Add when the recorder went first).
    pipeline_->Stop();
    evidence_.reset();
  }
  guidance::RecoveryController* recovery() override { return &recovery_.controller(); }

 private:
  events::EventBus& bus_;
  SimulatedObservations simulated_;
  DemoRecovery recovery_;  // the cooperative drone, seen by simulated_
  ResultPublisher publisher_;
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<evidence::EvidenceRecorder> evidence_;
  std::unique_ptr<display::SimulatedImageFeed> images_;
  std::unique_ptr<HealthPublisher> health_;
};

}  // namespace

DemoEngineOptions DemoOptions(const SiteConfig& site, double speed) {
  DemoEngineOptions o;
  o.cameras = site.demo_cameras;
  o.speed = speed;
  o.evidence = site.evidence.recorder;
  o.detector = site.detector;
  o.images_rate_hz = site.images_rate_hz;
  return o;
}

std::unique_ptr<RunningEngine> StartDemoEngine(events::EventBus& bus,
                                               const DemoEngineOptions& options) {
  if (options.cameras == DemoCameras::kRendered)
    return std::make_unique<RenderedDemo>(bus, options);
  return std::make_unique<SimulatedDemo>(bus, options);
}

std::string DemoRigJson() { return RigToJson(sim::PresetScenario("demo").rig); }

}  // namespace skywatch::server
