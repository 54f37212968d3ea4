#include "server/app/site_engine.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include <opencv2/core/utils/logger.hpp>

#include "engine/capture/aravis_source.h"
#include "engine/capture/file_sources.h"
#include "engine/capture/trigger_clock.h"
#include "engine/core/error.h"
#include "engine/core/log_line.h"
#include "engine/display/camera_images.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "server/app/health_publisher.h"
#include "server/app/mqtt_site_engine.h"
#include "server/app/result_publisher.h"
#include "server/scaleout/candidate_recording.h"

namespace skywatch::server {
namespace {

std::vector<std::unique_ptr<FrameSource>> Sources(const SiteConfig& site, const Rig& rig,
                                                  std::vector<AravisSource*>* cameras = nullptr) {
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (std::size_t c = 0; c < site.inputs.size(); ++c) {  // rig order
    std::unique_ptr<FrameSource> source = SiteInput(site, rig, c);
    if (cameras != nullptr && site.source == SiteSource::kAravis)
      cameras->push_back(static_cast<AravisSource*>(source.get()));
    sources.push_back(std::move(source));
  }
  return sources;
}

// FFmpeg's demuxers write their own complaints ("moov atom not found") to
// stderr, past OpenCV's log level: silenced while a file is probed, so a bad
// video is the one-line InputError below.
class QuietStderr {
 public:
  QuietStderr() : saved_(::dup(2)) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 2);
      ::close(null);
    }
  }
  ~QuietStderr() {
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_;
};

}  // namespace

std::unique_ptr<FrameSource> RecordingSource(const std::string& path, double fps, bool realtime) {
  if (std::filesystem::is_directory(path)) {
    ImageFolderOptions o;
    o.folder = path;
    o.fps = fps > 0 ? fps : 25;
    o.realtime = realtime;
    return std::make_unique<ImageFolderSource>(o);
  }
  VideoFileOptions o;
  o.path = path;
  o.fps = fps;
  o.realtime = realtime;
  return std::make_unique<VideoFileSource>(o);
}

std::unique_ptr<FrameSource> SiteInput(const SiteConfig& site, const Rig& rig, std::size_t c) {
  if (site.source == SiteSource::kVideo)
    return RecordingSource(site.inputs.at(c).second, site.fps, site.realtime);
  return std::make_unique<AravisSource>(SiteAravisOptions(site, rig, c));
}

AravisOptions SiteAravisOptions(const SiteConfig& site, const Rig& rig, std::size_t c) {
  const RigCamera& camera = rig.cameras.at(c);
  const std::string& device = site.inputs.at(c).second;
  const AravisSiteSettings& a = site.aravis;
  AravisOptions o;
  o.device_id = device;
  // The rig's image size is the region read out (the calibration's pixels).
  o.width = camera.camera.width();
  o.height = camera.camera.height();
  o.enable_fake_interface = site.aravis_fake;
  if (c < a.cameras.size()) {
    o.pixel_format = a.cameras[c].pixel_format;
    o.exposure_us = a.cameras[c].exposure_us;
    o.gain = a.cameras[c].gain_db;
  }
  o.to_8bit = true;  // the detector takes 8-bit images
  o.trigger = a.trigger;
  o.hardware_trigger_source = a.trigger_source;
  o.trigger_activation = a.trigger_activation;
  if (a.trigger == TriggerMode::kFreeRun && site.fps > 0) o.frame_rate_hz = site.fps;
  // Unrelated camera clocks: the host's reception time is the one clock
  // (frame-id sets take their time from it too).
  o.host_timestamps = true;
  o.name = "aravis:" + camera.id + "=" + device;
  // What the camera accepted, at every (re-)open: a camera clamps and rounds.
  // One write: the line must not be split by another thread's (serve's
  // start-up lines are written meanwhile; serve_video_test waits for it).
  o.on_open = [id = camera.id, device, asked = o](const AravisApplied& applied) {
    LogLine("skywatch serve: camera ", id, " (", device, "): ", FormatApplied(asked, applied));
  };
  return o;
}

PipelineOptions SitePipelineOptions(const SiteConfig& site) {
  if (site.source == SiteSource::kVideo)
    return site.realtime ? PipelineOptions::Live(SyncMode::kFrameId) : PipelineOptions::Offline();
  PipelineOptions o = PipelineOptions::Live(site.aravis.sync);
  SynchronizerOptions& sync = o.acquisition.sync;
  sync.tolerance = site.aravis.sync_tolerance;
  sync.max_wait = site.aravis.sync_max_wait;
  // GigE Vision block ids: 16 bit, 0 unused. Each camera counts from its
  // own acquisition start: a camera that starts late or re-opens after a
  // fault is aligned by arrival time (docs/pipeline.md), within less than
  // half a trigger period.
  sync.frame_id_wrap = 65536;
  sync.frame_id_skips_zero = true;
  sync.align_frame_ids = true;
  if (site.fps > 0)
    sync.align_window = std::min<TimeNs>(sync.align_window, static_cast<TimeNs>(0.4e9 / site.fps));
  // Triggered cameras deliver only on triggers: a pause of a hardware
  // trigger line is no fault; software triggers wait up to 2 s for every
  // camera to be armed (SoftwareTriggerClock) before the first.
  if (site.aravis.trigger == TriggerMode::kHardware)
    o.acquisition.capture.stall_timeout = 10'000'000'000;
  if (site.aravis.trigger == TriggerMode::kSoftware)
    o.acquisition.capture.stall_timeout = 3'000'000'000;
  return o;
}

void CheckSiteInputs(const SiteConfig& site, const std::string& config) {
  if (site.source == SiteSource::kDemo) return;
  if (site.source == SiteSource::kMqtt) {
    // The edge nodes detect and classify; a replay's recording must read.
    if (!site.mqtt.replay.empty()) (void)scaleout::ReadCandidateRecording(site.mqtt.replay);
    return;
  }
  LoadClassifierModel();  // a missing or corrupt model: exit 2 naming it, before serving
  if (site.source != SiteSource::kVideo) return;
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  auto sources = Sources(site, site.rig);
  for (std::size_t c = 0; c < sources.size(); ++c) {
    try {
      const QuietStderr quiet;
      sources[c]->Open();
      sources[c]->Close();
    } catch (const std::exception& e) {
      throw InputError(config + ": source.videos." + site.inputs[c].first + ": " + e.what());
    }
  }
}

namespace {

class SiteEngine : public RunningEngine {
 public:
  SiteEngine(events::EventBus& bus, const SiteConfig& site)
      : bus_(bus),
        rig_(std::make_shared<const Rig>(site.rig)),
        images_(static_cast<int>(rig_->cameras.size()), site.images_rate_hz),
        publisher_(bus, *rig_),
        evidence_(bus, CameraIds(*rig_), site.evidence.recorder),
        detector_options_(site.detector.options) {
    image_options_.rate_hz = site.images_rate_hz;
    SurveillanceOptions options;
    options.pipeline = SitePipelineOptions(site);
    // Live cameras (and real-time video): the first frame's model
    // initialisation runs beside the set stream (issue 24).
    options.background_start = site.source != SiteSource::kVideo || site.realtime;
    // The per-camera detect stage (detector + classifier, the same as
    // `skywatch detect` and `track --video`); a missing or corrupt model is
    // an InputError naming it, before any camera starts.
    options.detector = detector_options_;
    options.classifier = LoadClassifierModel();
    options.modalities = site.detector.modalities;
    options.before_detect = [this](int c, const Frame& f) { BeforeDetect(c, f); };
    std::vector<AravisSource*> cameras;
    try {
      pipeline_ =
          std::make_unique<SurveillancePipeline>(rig_, Sources(site, *rig_, &cameras), options,
                                                 [this](SurveillanceResult& r) { publisher_(r); });
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("serve: ") + e.what());
    }
    pipeline_->Start();
    // One trigger epoch for the whole array (the pipeline owns the cameras
    // and outlives the clock).
    if (site.source == SiteSource::kAravis && site.aravis.trigger == TriggerMode::kSoftware)
      trigger_ = std::make_unique<SoftwareTriggerClock>(cameras, site.fps);
    health_ = std::make_unique<HealthPublisher>(
        bus_, [this] { return pipeline_->Health(publisher_.last_t()); }, "site engine health");
  }
  ~SiteEngine() override {
    health_.reset();
    trigger_.reset();
    pipeline_->Stop();
  }

 private:
  // Before camera c's detect stage (on this camera's own thread): the frame
  // size check, and a display image now and then.
  void BeforeDetect(int c, const Frame& f) {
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

  static std::vector<CameraId> CameraIds(const Rig& rig) {
    std::vector<CameraId> ids;
    for (const RigCamera& cam : rig.cameras) ids.push_back(cam.id);
    return ids;
  }

  events::EventBus& bus_;
  std::shared_ptr<const Rig> rig_;  // the pipeline's too: one immutable copy
  display::CameraImageOptions image_options_;
  display::RateLimiter images_;
  ResultPublisher publisher_;
  evidence::EvidenceRecorder evidence_;  // alerts' snapshots and clips (engine/evidence)
  DetectorOptions detector_options_;     // every camera's (before pipeline_: its stages use it)
  std::unique_ptr<SurveillancePipeline> pipeline_;
  std::unique_ptr<SoftwareTriggerClock> trigger_;
  std::unique_ptr<HealthPublisher> health_;
};

}  // namespace

std::unique_ptr<RunningEngine> StartSiteEngine(events::EventBus& bus, const SiteConfig& site) {
  if (site.source == SiteSource::kDemo)
    throw std::invalid_argument("StartSiteEngine: the demo source is StartDemoEngine's");
  if (site.source == SiteSource::kMqtt) return StartMqttSiteEngine(bus, site);
  // OpenCV/FFmpeg warnings would break the one-line error contract.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  return std::make_unique<SiteEngine>(bus, site);
}

}  // namespace skywatch::server
