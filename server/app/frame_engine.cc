#include "server/app/frame_engine.h"

#include <stdexcept>
#include <string>

#include "engine/core/error.h"

namespace skywatch::server {
std::unique_ptr<SurveillancePipeline> StartSitePipeline(
    std::shared_ptr<const Rig> rig, std::vector<std::unique_ptr<FrameSource>> sources,
    const SurveillanceOptions& options, ResultPublisher& publisher) {
  std::unique_ptr<SurveillancePipeline> pipeline;
  try {
    pipeline = std::make_unique<SurveillancePipeline>(
        std::move(rig), std::move(sources), options,
        [&publisher](SurveillanceResult& r) { publisher(r); });
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("serve: ") + e.what());
  }
  pipeline->Start();
  return pipeline;
}

FrameEngine::FrameEngine(events::EventBus& bus, std::shared_ptr<const Rig> rig,
                         std::vector<std::unique_ptr<FrameSource>> sources,
                         const FrameEngineSettings& settings)
    : bus_(bus),
      rig_(std::move(rig)),
      images_(static_cast<int>(rig_->cameras.size()), settings.images_rate_hz),
      publisher_(bus, *rig_),
      evidence_(bus, RigCameraIds(*rig_), settings.evidence),
      detector_options_(settings.detector.options) {
  image_options_.rate_hz = settings.images_rate_hz;
  SurveillanceOptions options;
  options.pipeline = settings.pipeline;
  options.background_start = settings.background_start;
  // The per-camera detect stage (detector + classifier, the same as
  // `skywatch detect` and `track --video`).
  options.detector = detector_options_;
  options.classifier = LoadClassifierModel();
  options.modalities = settings.detector.modalities;
  options.before_detect = [this](int c, const Frame& f) { BeforeDetect(c, f); };
  pipeline_ = StartSitePipeline(rig_, std::move(sources), options, publisher_);
  health_ = std::make_unique<HealthPublisher>(
      bus_, [this] { return pipeline_->Health(publisher_.last_t()); }, "site engine health");
}

FrameEngine::~FrameEngine() {
  health_.reset();
  pipeline_->Stop();
}

void FrameEngine::BeforeDetect(int c, const Frame& f) {
  const RigCamera& cam = rig_->cameras[static_cast<std::size_t>(c)];
  if (f.image.cols != cam.camera.width() || f.image.rows != cam.camera.height())
    throw InputError("camera '" + cam.id + "': frames are " + std::to_string(f.image.cols) + "x" +
                     std::to_string(f.image.rows) + ", the rig says " +
                     std::to_string(cam.camera.width()) + "x" +
                     std::to_string(cam.camera.height()));
  if (images_.Due(c))
    bus_.Publish(display::EncodeCameraImage(cam.id, f.image, NsToSeconds(f.time), f.frame_id,
                                            image_options_));
  evidence_.AddFrame(c, NsToSeconds(f.time), f.frame_id, f.image);  // one copy when kept
}

}  // namespace skywatch::server
