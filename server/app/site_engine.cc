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
#include "server/app/frame_engine.h"
#include "server/app/mqtt_site_engine.h"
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
  if (site.source == SiteSource::kDemo) {
    // The rendered demo's cameras run the committed classifier.
    if (site.demo_cameras == DemoCameras::kRendered) LoadClassifierModel();
    return;
  }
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

// A configured site's cameras or recordings in a FrameEngine, and for
// software-triggered Aravis cameras the clock that fires them.
class SiteEngine : public RunningEngine {
 public:
  SiteEngine(events::EventBus& bus, const SiteConfig& site) {
    FrameEngineSettings settings;
    settings.pipeline = SitePipelineOptions(site);
    // Live cameras (and real-time video): the first frame's model
    // initialisation runs beside the set stream (issue 24).
    settings.background_start = site.source != SiteSource::kVideo || site.realtime;
    settings.detector = site.detector;
    settings.images_rate_hz = site.images_rate_hz;
    settings.evidence = site.evidence.recorder;
    std::vector<AravisSource*> cameras;
    auto rig = std::make_shared<const Rig>(site.rig);
    frames_ = std::make_unique<FrameEngine>(bus, rig, Sources(site, *rig, &cameras), settings);
    // One trigger epoch for the whole array (the pipeline owns the cameras
    // and outlives the clock).
    if (site.source == SiteSource::kAravis && site.aravis.trigger == TriggerMode::kSoftware)
      trigger_ = std::make_unique<SoftwareTriggerClock>(cameras, site.fps);
  }

 private:
  std::unique_ptr<FrameEngine> frames_;
  std::unique_ptr<SoftwareTriggerClock> trigger_;  // last: stops first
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
