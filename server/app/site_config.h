#pragma once
// The site configuration of `skywatch serve --config site.json`
// (docs/server.md "Site configuration"): where the frames come from, the
// camera layout, the protected zones and the alert rules' parameters.
// Strict: unknown keys, wrong types, missing files and bad zones are an
// InputError naming the file and the JSON path.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/alerts/zone.h"
#include "engine/alerts/zone_alerter.h"
#include "engine/camera/rig.h"
#include "engine/capture/aravis_source.h"
#include "engine/classification/classifier.h"
#include "engine/core/types.h"
#include "engine/detection/detector.h"
#include "engine/pipeline/synchronizer.h"
#include "server/app/c2_config.h"
#include "server/app/evidence_config.h"
#include "server/app/history_config.h"
#include "server/scaleout/candidate_inbox.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::server {

enum class SiteSource {
  kDemo,    // the built-in demo site: the simulator's demo preset (DemoCameras)
  kVideo,   // recorded videos, one per camera
  kAravis,  // GigE Vision / USB3 Vision cameras through Aravis
  kMqtt,    // edge nodes' candidates over an MQTT broker (docs/scale-out.md)
};
const char* SiteSourceName(SiteSource source);

// The demo site's cameras (the demo source's "cameras", serve --demo-cameras):
enum class DemoCameras {
  // observation mode: the simulator's candidates stand for the cameras and
  // detectors (a few percent of a core; the default: docs/architecture.md
  // "The demo site" says what keeps kRendered from being it)
  kSimulated,
  // frames rendered live and the production detector and classifier on
  // them: the whole pipeline, as a site with cameras runs it (about a core)
  kRendered,
};
// "rendered" / "simulated"; std::invalid_argument for any other text.
DemoCameras ParseDemoCameras(const std::string& text);

// One Aravis camera's image settings: the source's, or the camera's own
// where its entry is an object (docs/server.md "Aravis camera settings").
struct AravisCameraSettings {
  std::string pixel_format = "Mono8";
  std::optional<double> exposure_us;
  std::optional<double> gain_db;
};

// The "aravis" source's acquisition: settings per camera (rig order, like
// SiteConfig::inputs), the array's trigger and how frames become sets.
struct AravisSiteSettings {
  std::vector<AravisCameraSettings> cameras;
  TriggerMode trigger = TriggerMode::kFreeRun;
  std::string trigger_source = "Line1";  // kHardware
  std::optional<std::string> trigger_activation;
  // Default: by timestamp (host reception time) for free-running cameras,
  // by frame id for a triggered array (every camera counts the same triggers).
  SyncMode sync = SyncMode::kTimestamp;
  TimeNs sync_tolerance = 5'000'000;  // kTimestamp
  TimeNs sync_max_wait = 100'000'000;
};

// The optional "calibration" section: where the browser wizard's lamp
// flight comes from (docs/calibration.md "Wizard", site configs).
struct SiteCalibrationSettings {
  // Per camera (rig order, any subset): a recording of the flight (video or
  // image folder, resolved against the config's folder). A camera not named
  // flies on its own video (video sites); Aravis cameras need one (no live
  // flight yet, server/app/site_calibration.h).
  std::vector<std::pair<CameraId, std::string>> flights;
  double fps = 0;  // image-folder flights' rate (25 by default), override of the videos'
  int target_correspondences = 400;  // "enough spots" from here on
};

// The optional "detector" section: detector options of every camera of a
// video or Aravis site (docs/server.md "Detector").
struct SiteDetectorSettings {
  // Every camera's detector options, one key per field (detector_config.h);
  // with the model's settings for the camera's modality added
  // (CameraDetectStageOptions::detector).
  DetectorOptions options;
  // The cameras' modalities given here ("modality": one for every camera
  // or {"<camera id>": ...}; docs/classification.md "Modalities"), by
  // camera id: they override the rig's (RigCamera::modality), which a camera
  // not named here runs with (CameraModalities, engine/camera/rig.h); kAuto
  // when neither says (guessed from the first frame).
  ModalityChoices modalities;
};

// The "mqtt" source: the fusion node of a scaled-out site
// (docs/scale-out.md): which broker, which site's topics, which node serves
// which rig cameras, how frame sets are rebuilt across nodes.
struct MqttSiteSettings {
  scaleout::BrokerSettings broker;
  std::string site;                          // skywatch/v1/<site>/...
  std::vector<scaleout::NodeCameras> nodes;  // every rig camera in exactly one
  TimeNs sync_tolerance = 5'000'000;         // one instant's spread of capture stamps
  TimeNs sync_max_wait = 100'000'000;
  TimeNs clock_tolerance = 5'000'000;  // a node's estimated clock offset beyond: not fused
  std::string record;                  // a candidate-stream recording to write ("": none)
  // A recording to re-run instead of the broker (server/scaleout/candidate_recording.h).
  std::string replay;
};

struct SiteConfig {
  std::string name = "demo";
  SiteSource source = SiteSource::kDemo;
  DemoCameras demo_cameras = DemoCameras::kSimulated;  // kDemo
  // The camera layout, parsed once when the config is read (the engine's rig
  // parser); no cameras for the demo (the simulator has its own rig).
  Rig rig;
  // Per camera of the rig, in rig order: a video path (kVideo, resolved
  // against the config's folder), an Aravis device id (kAravis) or the
  // camera's edge node (kMqtt).
  std::vector<std::pair<CameraId, std::string>> inputs;
  // kVideo: replay at the recordings' rate with live policies (true), or
  // every frame as fast as possible (false: offline policies). An input may
  // be a folder of images (frame id = position in name order).
  bool realtime = true;
  // kVideo: frames per second of image folders (and override of the
  // videos' own rate); kAravis: the cameras' free-run frame rate, or the
  // rate serve fires software triggers at. 0 = the files' own (25 for a
  // folder) / the cameras' setting.
  double fps = 0;
  bool aravis_fake = false;   // kAravis: enable Aravis's in-process "Fake" interface (tests, demos)
  AravisSiteSettings aravis;  // kAravis
  MqttSiteSettings mqtt;      // kMqtt (inputs: camera -> its node)
  // Camera images for the console (engine/display): per camera, per second.
  double images_rate_hz = 2;
  std::vector<alerts::Zone> zones;
  alerts::AlertRules rules;
  SiteCalibrationSettings calibration;
  SiteDetectorSettings detector;
  // Live C2 outputs (docs/c2.md "Live outputs"); none without a "c2" section.
  C2Settings c2;
  // The alerts' recorder, media retention and incident grouping (the
  // optional "evidence" section, docs/server.md "Evidence").
  EvidenceSettings evidence = DefaultEvidenceSettings(false);
  // The stored track history's retention (the optional "history" section).
  HistorySettings history;
};

SiteConfig ParseSiteConfig(const std::string& text, const std::string& source,
                           const std::string& base_dir);
SiteConfig ReadSiteConfig(const std::string& path);

// What `serve` runs without --config: the demo source with `cameras`, two
// zones on the demo drones' paths, default rules.
SiteConfig DemoSiteConfig(DemoCameras cameras = DemoCameras::kSimulated);
// The demo's simulated cameras: no full-size frames (the evidence rings then
// keep the console's renders, DefaultEvidenceSettings).
bool SimulatedFrames(const SiteConfig& config);

}  // namespace skywatch::server
