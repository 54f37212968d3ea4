#include "server/app/site_config.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "engine/io/strict_json.h"
#include "server/app/detector_config.h"
#include "server/http/zone_json.h"
#include "server/scaleout/broker_config.h"

namespace skywatch::server {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string ReadText(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + ": cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();  // its parser checks UTF-8 and names the file
}

fs::path Resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  return p.is_absolute() || base_dir.empty() ? p : fs::path(base_dir) / p;
}

// "rig": a path to rig.json or the rig object itself, parsed by the engine's
// rig parser either way.
Rig SiteRig(io::StrictObject& site, const std::string& source, const std::string& base_dir) {
  const json& rig = site.Get("rig");
  const std::string path = site.ChildPath("rig");
  if (rig.is_string()) {
    const fs::path file = Resolve(rig.get<std::string>(), base_dir);
    return ParseRig(ReadText(file, source + ": " + path), file.string());
  }
  if (!rig.is_object()) io::FailAt(source, path, "expected a rig.json path or a rig object");
  return ParseRig(DumpJson(rig), source + ": " + path);  // throws InputError naming the problem
}

DemoCameras DemoCamerasAt(io::StrictObject& o) {
  const std::string text = o.String("cameras", "simulated");
  try {
    return ParseDemoCameras(text);
  } catch (const std::invalid_argument& e) {
    o.Fail("cameras", e.what());
  }
}

SiteSource ParseSourceType(io::StrictObject& o) {
  const std::string type = o.String("type");
  if (type == "demo") return SiteSource::kDemo;
  if (type == "video") return SiteSource::kVideo;
  if (type == "aravis") return SiteSource::kAravis;
  if (type == "mqtt") return SiteSource::kMqtt;
  o.Fail("type", "expected \"demo\", \"video\", \"aravis\" or \"mqtt\", found \"" + type + "\"");
}

// {"cam1": ..., ...}: one entry per rig camera, in rig order (the values
// unchecked, with their JSON paths).
struct CameraEntry {
  CameraId camera;
  const json* value;
  std::string path;
};

std::vector<CameraEntry> PerCamera(io::StrictObject& o, const std::string& key, const Rig& rig,
                                   const std::string& source) {
  const json& map = o.Get(key);
  const std::string path = o.ChildPath(key);
  if (!map.is_object()) io::FailAt(source, path, "expected {\"<camera id>\": ..., ...}");
  std::vector<CameraEntry> out;
  for (const auto& camera : rig.cameras) {
    if (!map.contains(camera.id)) io::FailAt(source, path, "no entry for camera " + camera.id);
    out.push_back({camera.id, &map.at(camera.id), path + "." + camera.id});
  }
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (rig.IndexOf(it.key()) < 0) {
      io::FailAt(source, path + "." + it.key(), "not a camera of the rig");
    }
  }
  return out;
}

std::string Short(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// pixel_format, exposure_us, gain_db of `o` over `defaults`.
AravisCameraSettings CameraSettings(io::StrictObject& o, AravisCameraSettings s) {
  if (o.Has("pixel_format")) {
    s.pixel_format = o.String("pixel_format");
    const auto& formats = AravisPixelFormats();
    if (std::find(formats.begin(), formats.end(), s.pixel_format) == formats.end())
      o.Fail("pixel_format", "\"" + s.pixel_format + "\" is not one of " + Joined(formats));
  }
  if (o.Has("exposure_us")) s.exposure_us = o.Number("exposure_us", 0, 1, 1e7);
  if (o.Has("gain_db")) s.gain_db = o.Number("gain_db", 0, -100, 100);
  return s;
}

// "trigger": "free_run" | "software" | {"mode": ..., "source": "Line1",
// "activation": "RisingEdge"} (source and activation: hardware only).
void ParseTrigger(io::StrictObject& src, AravisSiteSettings& a) {
  if (!src.Has("trigger")) return;
  const json& t = src.Get("trigger");
  const std::string path = src.ChildPath("trigger");
  const auto mode_of = [&](const std::string& mode, const std::string& at) {
    if (mode == "free_run") return TriggerMode::kFreeRun;
    if (mode == "software") return TriggerMode::kSoftware;
    if (mode == "hardware") return TriggerMode::kHardware;
    io::FailAt(src.source(), at,
               "expected \"free_run\", \"software\" or \"hardware\", found \"" + mode + "\"");
  };
  if (t.is_string()) {
    a.trigger = mode_of(t.get<std::string>(), path);
    return;
  }
  if (!t.is_object()) io::FailAt(src.source(), path, "expected a mode string or an object");
  io::StrictObject o = src.Object("trigger");
  a.trigger = mode_of(o.String("mode"), o.ChildPath("mode"));
  if (a.trigger == TriggerMode::kHardware) {
    a.trigger_source = o.String("source", a.trigger_source);
    if (a.trigger_source.empty()) o.Fail("source", "must not be empty");
    if (o.Has("activation")) {
      static const std::vector<std::string> kActivations = {"RisingEdge", "FallingEdge", "AnyEdge",
                                                            "LevelHigh", "LevelLow"};
      a.trigger_activation = o.String("activation");
      if (std::find(kActivations.begin(), kActivations.end(), *a.trigger_activation) ==
          kActivations.end())
        o.Fail("activation",
               "\"" + *a.trigger_activation + "\" is not one of " + Joined(kActivations));
    }
  }
  for (const char* key : {"source", "activation"}) {
    if (a.trigger != TriggerMode::kHardware && o.Has(key))
      o.Fail(key, "only for the hardware trigger");
  }
  o.Done();
}

// "sync": {"mode": "frame_id" | "timestamp", "tolerance_ms", "max_wait_ms"}.
void ParseSync(io::StrictObject& src, double fps, AravisSiteSettings& a) {
  a.sync = a.trigger == TriggerMode::kFreeRun ? SyncMode::kTimestamp : SyncMode::kFrameId;
  if (!src.Has("sync")) return;
  io::StrictObject o = src.Object("sync");
  if (o.Has("mode")) {
    const std::string mode = o.String("mode");
    if (mode == "frame_id") {
      a.sync = SyncMode::kFrameId;
    } else if (mode == "timestamp") {
      a.sync = SyncMode::kTimestamp;
    } else {
      o.Fail("mode", "expected \"frame_id\" or \"timestamp\", found \"" + mode + "\"");
    }
  }
  if (a.sync == SyncMode::kFrameId && a.trigger == TriggerMode::kFreeRun) {
    o.Fail("mode",
           "frame_id needs a shared trigger (source.trigger software or hardware): free-running "
           "cameras count their frames independently");
  }
  if (a.sync == SyncMode::kTimestamp && o.Has("tolerance_ms")) {
    const double ms = o.Number("tolerance_ms", 5, 0.01, 1000);
    if (fps > 0 && ms >= 500 / fps)
      o.Fail("tolerance_ms", "must be below half the frame period (" + Short(500 / fps) +
                                 " ms at " + Short(fps) + " fps)");
    a.sync_tolerance = static_cast<TimeNs>(ms * 1e6);
  }
  if (a.sync == SyncMode::kFrameId && o.Has("tolerance_ms"))
    o.Fail("tolerance_ms", "only for sync by timestamp (frame_id sets are exact)");
  if (o.Has("max_wait_ms"))
    a.sync_max_wait = static_cast<TimeNs>(o.Number("max_wait_ms", 100, 1, 10000) * 1e6);
  o.Done();
}

// The "aravis" source: device per camera (a string, or an object with
// "device" and that camera's settings), the shared settings, trigger, sync.
void ParseAravis(io::StrictObject& src, const std::string& source, SiteConfig& config) {
  config.fps = src.Number("fps", 0, 0, 1000);
  config.aravis_fake = src.Bool("fake_interface", false);
  AravisSiteSettings& a = config.aravis;
  const AravisCameraSettings shared = CameraSettings(src, {});
  ParseTrigger(src, a);
  if (a.trigger == TriggerMode::kSoftware && config.fps <= 0)
    src.Fail("fps", "the software trigger needs the rate to fire it at (fps > 0)");
  if (a.trigger == TriggerMode::kHardware && src.Has("fps"))
    src.Fail("fps", "the hardware trigger line sets the frame rate: give no fps");
  ParseSync(src, config.fps, a);
  for (const CameraEntry& e : PerCamera(src, "cameras", config.rig, source)) {
    if (e.value->is_string()) {
      config.inputs.emplace_back(e.camera, e.value->get<std::string>());
      a.cameras.push_back(shared);
      continue;
    }
    if (!e.value->is_object())
      io::FailAt(source, e.path, "expected a device id or {\"device\": ..., settings}");
    io::StrictObject camera(*e.value, e.path, &source);
    config.inputs.emplace_back(e.camera, camera.String("device"));
    a.cameras.push_back(CameraSettings(camera, shared));
    camera.Done();
  }
}

std::string ExistingFile(const std::string& value, const std::string& base_dir,
                         const std::string& source, const std::string& path) {
  const fs::path file = Resolve(value, base_dir);
  if (!fs::is_regular_file(file)) io::FailAt(source, path, "no such file " + file.string());
  return file.string();
}

// The "mqtt" source: {"broker": {...}, "site": "north", "nodes": {"edge1":
// ["cam1", "cam2"], ...}, "sync": {"tolerance_ms", "max_wait_ms"},
// "clock_tolerance_ms": 5, "record": "candidates.jsonl"}.
void ParseMqtt(io::StrictObject& src, const std::string& source, const std::string& base_dir,
               SiteConfig& config) {
  MqttSiteSettings& m = config.mqtt;
  if (src.Has("replay")) {
    m.replay = ExistingFile(src.String("replay"), base_dir, source, src.ChildPath("replay"));
    if (src.Has("broker")) src.Fail("broker", "a replay reads its recording, not the broker");
  } else {
    m.broker = scaleout::ParseBroker(src, "broker", base_dir);
  }
  m.site = src.String("site");
  try {
    scaleout::CheckName(m.site, "site");
  } catch (const InputError& e) {
    src.Fail("site", e.what());
  }
  const json& nodes = src.Get("nodes");
  const std::string path = src.ChildPath("nodes");
  if (!nodes.is_object() || nodes.empty())
    io::FailAt(source, path, "expected {\"<node>\": [\"<camera id>\", ...], ...}");
  std::map<CameraId, std::string> node_of;
  for (auto it = nodes.begin(); it != nodes.end(); ++it) {
    const std::string at = path + "." + it.key();
    try {
      scaleout::CheckName(it.key(), "node");
    } catch (const InputError& e) {
      io::FailAt(source, at, e.what());
    }
    if (!it.value().is_array() || it.value().empty())
      io::FailAt(source, at, "expected a non-empty list of camera ids");
    scaleout::NodeCameras n{it.key(), {}};
    for (std::size_t i = 0; i < it.value().size(); ++i) {
      const json& id = it.value()[i];
      const std::string where = io::IndexPath(at, i);
      if (!id.is_string() || config.rig.IndexOf(id.get<std::string>()) < 0)
        io::FailAt(source, where, "not a camera of the rig");
      if (!node_of.emplace(id.get<std::string>(), it.key()).second)
        io::FailAt(source, where, "camera already served by node " + node_of[id]);
      n.cameras.push_back(id.get<std::string>());
    }
    m.nodes.push_back(std::move(n));
  }
  for (const auto& camera : config.rig.cameras) {
    if (!node_of.count(camera.id)) io::FailAt(source, path, "no node serves camera " + camera.id);
    config.inputs.emplace_back(camera.id, node_of[camera.id]);
  }
  if (src.Has("sync")) {
    io::StrictObject o = src.Object("sync");
    if (o.Has("tolerance_ms"))
      m.sync_tolerance = static_cast<TimeNs>(o.Number("tolerance_ms", 5, 0.01, 1000) * 1e6);
    if (o.Has("max_wait_ms"))
      m.sync_max_wait = static_cast<TimeNs>(o.Number("max_wait_ms", 100, 1, 10000) * 1e6);
    o.Done();
  }
  if (src.Has("clock_tolerance_ms"))
    m.clock_tolerance = static_cast<TimeNs>(src.Number("clock_tolerance_ms", 5, 0.01, 1e6) * 1e6);
  if (src.Has("record")) m.record = Resolve(src.String("record"), base_dir).string();
}

// A video file or image folder named at `path` of `source`, resolved.
std::string ExistingRecording(const std::string& value, const std::string& base_dir,
                              const std::string& source, const std::string& path) {
  const fs::path file = Resolve(value, base_dir);
  if (!fs::is_regular_file(file) && !fs::is_directory(file))
    io::FailAt(source, path, "no such file or folder " + file.string());
  return file.string();
}

// "calibration": {"flights": {"cam1": "flight/cam1.avi", ...}, "fps": 25,
// "target_correspondences": 400} (all optional; flights for any cameras).
SiteCalibrationSettings ParseCalibration(io::StrictObject& site, const SiteConfig& config,
                                         const std::string& source, const std::string& base_dir) {
  SiteCalibrationSettings c;
  if (!site.Has("calibration")) return c;
  io::StrictObject o = site.Object("calibration");
  if (config.source == SiteSource::kDemo)
    site.Fail("calibration", "the demo source flies the simulated calibration flight: give none");
  if (o.Has("flights")) {
    const json& flights = o.Get("flights");
    const std::string path = o.ChildPath("flights");
    if (!flights.is_object()) io::FailAt(source, path, "expected {\"<camera id>\": path, ...}");
    const Rig& rig = config.rig;
    for (auto it = flights.begin(); it != flights.end(); ++it) {
      if (rig.IndexOf(it.key()) < 0)
        io::FailAt(source, path + "." + it.key(), "not a camera of the rig");
    }
    for (const auto& camera : rig.cameras) {  // rig order
      if (!flights.contains(camera.id)) continue;
      const json& value = flights.at(camera.id);
      const std::string at = path + "." + camera.id;
      if (!value.is_string()) io::FailAt(source, at, "expected a video or image folder path");
      c.flights.emplace_back(camera.id,
                             ExistingRecording(value.get<std::string>(), base_dir, source, at));
    }
  }
  c.fps = o.Number("fps", 0, 0, 1000);
  c.target_correspondences = o.Int("target_correspondences", 400, 30, 1000000);
  o.Done();
  return c;
}

// A modality name at `path`; InputError naming the path otherwise.
ClassifierOptions::ModalityChoice ModalityAt(const json& value, const std::string& source,
                                             const std::string& path) {
  ClassifierOptions::ModalityChoice choice;
  if (!value.is_string() || !ParseModalityChoice(value.get<std::string>(), &choice))
    io::FailAt(source, path,
               "expected \"auto\", \"visible\", \"thermal\" or \"mono-visible\", found " +
                   DumpJson(value));
  return choice;
}

// "detector": {<DetectorOptions' fields> (detector_config.h), "modality":
// "mono-visible" | {"cam1": "thermal", ...}} (optional; cameras not named:
// the rig's).
SiteDetectorSettings ParseDetector(io::StrictObject& site, const SiteConfig& config,
                                   const std::string& source) {
  SiteDetectorSettings d;
  if (!site.Has("detector")) return d;
  io::StrictObject o = site.Object("detector");
  if (config.source == SiteSource::kDemo && config.demo_cameras == DemoCameras::kSimulated)
    site.Fail("detector", "the demo's simulated cameras simulate their detections: give none");
  if (config.source == SiteSource::kMqtt)
    site.Fail("detector", "the edge nodes detect: give it in their configs");
  d.options = ParseDetectorOptions(o);
  if (o.Has("modality") && config.source == SiteSource::kDemo)
    o.Fail("modality", "the demo's rendered cameras are mono visible-light cameras: give none");
  if (o.Has("modality")) {
    const json& m = o.Get("modality");
    const std::string path = o.ChildPath("modality");
    if (m.is_object()) {
      for (auto it = m.begin(); it != m.end(); ++it) {
        if (config.rig.IndexOf(it.key()) < 0)
          io::FailAt(source, path + "." + it.key(), "not a camera of the rig");
      }
      for (const RigCamera& camera : config.rig.cameras) {
        if (m.contains(camera.id))
          d.modalities[camera.id] = ModalityAt(m.at(camera.id), source, path + "." + camera.id);
      }
    } else {
      const ClassifierOptions::ModalityChoice all = ModalityAt(m, source, path);
      for (const RigCamera& camera : config.rig.cameras) d.modalities[camera.id] = all;
    }
  }
  o.Done();
  return d;
}

}  // namespace

const char* SiteSourceName(SiteSource source) {
  switch (source) {
    case SiteSource::kDemo:
      return "demo";
    case SiteSource::kVideo:
      return "video";
    case SiteSource::kAravis:
      return "aravis";
    case SiteSource::kMqtt:
      return "mqtt";
  }
  return "?";
}

SiteConfig ParseSiteConfig(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  const json doc = io::ParseJsonWithPaths(text, source);
  io::StrictObject site(doc, "", &source);
  SiteConfig config;
  if (site.Has("version")) site.Int("version", 1, 1, 1);  // the only version so far
  config.name = site.String("name", "site");
  io::StrictObject src = site.Object("source");
  config.source = ParseSourceType(src);
  if (config.source == SiteSource::kDemo) {
    if (site.Has("rig")) {
      site.Fail("rig", "the demo source simulates its own cameras: give no rig");
    }
    config.demo_cameras = DemoCamerasAt(src);
  } else {
    config.rig = SiteRig(site, source, base_dir);
  }
  if (config.source == SiteSource::kVideo) {
    for (const CameraEntry& e : PerCamera(src, "videos", config.rig, source)) {
      if (!e.value->is_string()) io::FailAt(source, e.path, "expected a string");
      config.inputs.emplace_back(e.camera, e.value->get<std::string>());
    }
    for (auto& [camera, video] : config.inputs)
      video = ExistingRecording(video, base_dir, source, src.ChildPath("videos") + "." + camera);
    config.realtime = src.Bool("realtime", true);
    config.fps = src.Number("fps", 0, 0, 1000);
  } else if (config.source == SiteSource::kAravis) {
    ParseAravis(src, source, config);
  } else if (config.source == SiteSource::kMqtt) {
    ParseMqtt(src, source, base_dir, config);
  }
  if (src.Has("images_rate_hz")) config.images_rate_hz = src.Number("images_rate_hz", 2, 0, 30);
  src.Done();
  if (site.Has("zones")) {
    const json& zones = site.Array("zones");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < zones.size(); ++i) {
      const std::string path = io::IndexPath("zones", i);
      alerts::Zone zone = ParseZone(zones[i], path, source);
      if (!ids.insert(zone.id).second) io::FailAt(source, path + ".id", "duplicate zone id");
      config.zones.push_back(std::move(zone));
    }
  }
  if (site.Has("alerts")) config.rules = ParseAlertRules(site.Get("alerts"), "alerts", source);
  config.calibration = ParseCalibration(site, config, source, base_dir);
  config.detector = ParseDetector(site, config, source);
  config.c2 = ParseC2Settings(site, config.rig.site, config.source == SiteSource::kDemo);
  config.evidence = ParseEvidenceSettings(site, SimulatedFrames(config));
  config.history = ParseHistorySettings(site);
  site.Done();
  return config;
}

SiteConfig ReadSiteConfig(const std::string& path) {
  const std::string text = ReadText(path, "--config");
  return ParseSiteConfig(text, path, fs::path(path).parent_path().string());
}

DemoCameras ParseDemoCameras(const std::string& text) {
  if (text == "rendered") return DemoCameras::kRendered;
  if (text == "simulated") return DemoCameras::kSimulated;
  throw std::invalid_argument("expected \"rendered\" or \"simulated\", found \"" + text + "\"");
}

bool SimulatedFrames(const SiteConfig& config) {
  return config.source == SiteSource::kDemo && config.demo_cameras == DemoCameras::kSimulated;
}

SiteConfig DemoSiteConfig(DemoCameras cameras) {
  SiteConfig config;
  config.name = "demo";
  config.source = SiteSource::kDemo;
  config.demo_cameras = cameras;
  config.evidence = DefaultEvidenceSettings(SimulatedFrames(config));
  // On the demo preset's paths (`skywatch simulate --print-preset demo`):
  // uav1's first leg, (-30,-20,40) -> (40,-15,45) at 8 m/s, crosses "tower"
  // about 3 s after the start; uav2 wanders around (8, 8, 30) +- 35 m, mostly
  // inside "inner-field" (loiter), and uav3's lawnmower at 70 m crosses both.
  config.zones.push_back({"tower", alerts::CylinderShape{{5, -17.5}, 8}, 0, 80});
  config.zones.push_back(
      {"inner-field", alerts::PrismShape{{{-15, -5}, {30, -5}, {30, 30}, {-15, 30}}}, 0, 60});
  return config;
}

}  // namespace skywatch::server
