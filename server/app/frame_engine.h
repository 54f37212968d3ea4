#pragma once
// The engine of a site whose cameras deliver frames (serve's "video" and
// "aravis" sources, and the demo site's rendered cameras): the surveillance
// pipeline (engine/pipeline/surveillance_pipeline.h) with the production
// detector and classifier per camera. It publishes TrackUpdate every frame
// set, HealthUpdate every second, the console's CandidateUpdate and
// CameraImage events (engine/display), and feeds the alerts' evidence
// recorder (engine/evidence) with the frames, so the server, store and
// console see one kind of site whatever the frames come from.
#include <memory>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/capture/frame_source.h"
#include "engine/display/camera_images.h"
#include "engine/events/events.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "server/app/health_publisher.h"
#include "server/app/result_publisher.h"
#include "server/app/site_config.h"

namespace skywatch::server {

// The site's pipeline on `sources` (rig order) publishing through
// `publisher`, started; a source list or option the pipeline refuses is an
// InputError ("serve: ..."). Every engine of serve starts its pipeline here.
std::unique_ptr<SurveillancePipeline> StartSitePipeline(
    std::shared_ptr<const Rig> rig, std::vector<std::unique_ptr<FrameSource>> sources,
    const SurveillanceOptions& options, ResultPublisher& publisher);

struct FrameEngineSettings {
  PipelineOptions pipeline;      // live or offline policies, synchronisation
  bool background_start = true;  // the first frame's model initialisation beside the set stream
  SiteDetectorSettings detector;
  double images_rate_hz = 2;  // console images per camera and second
  evidence::EvidenceOptions evidence;
};

class FrameEngine {
 public:
  // Starts the pipeline on `sources` (rig order). The committed classifier
  // model is loaded first: a missing or corrupt one is an InputError naming
  // it; so is a source list the pipeline refuses ("serve: ...").
  FrameEngine(events::EventBus& bus, std::shared_ptr<const Rig> rig,
              std::vector<std::unique_ptr<FrameSource>> sources,
              const FrameEngineSettings& settings);
  // Stops the health stream, then the pipeline (drains its stages).
  ~FrameEngine();
  FrameEngine(const FrameEngine&) = delete;
  FrameEngine& operator=(const FrameEngine&) = delete;

 private:
  // Before camera c's detect stage (on this camera's own thread): the frame
  // size check, a display image now and then, the evidence ring.
  void BeforeDetect(int c, const Frame& f);

  events::EventBus& bus_;
  std::shared_ptr<const Rig> rig_;  // the pipeline's too: one immutable copy
  display::CameraImageOptions image_options_;
  display::RateLimiter images_;
  ResultPublisher publisher_;
  evidence::EvidenceRecorder evidence_;  // alerts' snapshots and clips
  DetectorOptions detector_options_;     // every camera's (before pipeline_: its stages use it)
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<HealthPublisher> health_;
};

}  // namespace skywatch::server
