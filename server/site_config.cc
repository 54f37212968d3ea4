#include "server/site_config.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/core/error.h"
#include "engine/io/rig_io.h"
#include "engine/sim/strict_json.h"
#include "server/zone_json.h"

namespace skywatch::server {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string ReadText(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + ": cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path Resolve(const std::string& path, const std::string& base_dir) {
  const fs::path p(path);
  return p.is_absolute() || base_dir.empty() ? p : fs::path(base_dir) / p;
}

// "rig": a path to rig.json or the rig object itself; validated by the
// engine's parser either way.
std::string RigText(sim::StrictObject& site, const std::string& source,
                    const std::string& base_dir) {
  const json& rig = site.Get("rig");
  const std::string path = site.ChildPath("rig");
  std::string text;
  std::string rig_source;
  if (rig.is_string()) {
    const fs::path file = Resolve(rig.get<std::string>(), base_dir);
    text = ReadText(file, source + ": " + path);
    rig_source = file.string();
  } else if (rig.is_object()) {
    text = rig.dump();
    rig_source = source + ": " + path;
  } else {
    sim::FailAt(source, path, "expected a rig.json path or a rig object");
  }
  ParseRig(text, rig_source);  // throws InputError naming the problem
  return text;
}

SiteSource ParseSourceType(sim::StrictObject& o) {
  const std::string type = o.String("type");
  if (type == "demo") return SiteSource::kDemo;
  if (type == "video") return SiteSource::kVideo;
  if (type == "aravis") return SiteSource::kAravis;
  o.Fail("type", "expected \"demo\", \"video\" or \"aravis\", found \"" + type + "\"");
}

// {"cam1": "...", ...}: one entry per rig camera, in rig order.
std::vector<std::pair<CameraId, std::string>> PerCamera(sim::StrictObject& o,
                                                        const std::string& key,
                                                        const std::string& rig_json,
                                                        const std::string& source) {
  const json& map = o.Get(key);
  const std::string path = o.ChildPath(key);
  if (!map.is_object()) sim::FailAt(source, path, "expected {\"<camera id>\": \"...\", ...}");
  const Rig rig = ParseRig(rig_json, source + ": rig");
  std::vector<std::pair<CameraId, std::string>> out;
  for (const auto& camera : rig.cameras) {
    if (!map.contains(camera.id)) sim::FailAt(source, path, "no entry for camera " + camera.id);
    const json& v = map.at(camera.id);
    if (!v.is_string()) sim::FailAt(source, path + "." + camera.id, "expected a string");
    out.emplace_back(camera.id, v.get<std::string>());
  }
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (rig.IndexOf(it.key()) < 0) {
      sim::FailAt(source, path + "." + it.key(), "not a camera of the rig");
    }
  }
  return out;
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
  }
  return "?";
}

SiteConfig ParseSiteConfig(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  const json doc = sim::ParseJsonWithPaths(text, source);
  sim::StrictObject site(doc, "", &source);
  SiteConfig config;
  if (site.Has("version")) site.Int("version", 1, 1, 1);  // the only version so far
  config.name = site.String("name", "site");
  sim::StrictObject src = site.Object("source");
  config.source = ParseSourceType(src);
  if (config.source == SiteSource::kDemo) {
    if (site.Has("rig")) {
      site.Fail("rig", "the demo source simulates its own cameras: give no rig");
    }
  } else {
    config.rig_json = RigText(site, source, base_dir);
  }
  if (config.source == SiteSource::kVideo) {
    config.inputs = PerCamera(src, "videos", config.rig_json, source);
    for (auto& [camera, video] : config.inputs) {
      const fs::path file = Resolve(video, base_dir);
      if (!fs::is_regular_file(file) && !fs::is_directory(file)) {
        sim::FailAt(source, src.ChildPath("videos") + "." + camera,
                    "no such file or folder " + file.string());
      }
      video = file.string();
    }
    config.realtime = src.Bool("realtime", true);
    config.fps = src.Number("fps", 0, 0, 1000);
  } else if (config.source == SiteSource::kAravis) {
    config.inputs = PerCamera(src, "cameras", config.rig_json, source);
    config.fps = src.Number("fps", 0, 0, 1000);
    config.aravis_fake = src.Bool("fake_interface", false);
  }
  if (src.Has("images_rate_hz")) config.images_rate_hz = src.Number("images_rate_hz", 2, 0, 30);
  src.Done();
  if (site.Has("zones")) {
    const json& zones = site.Array("zones");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < zones.size(); ++i) {
      const std::string path = sim::IndexPath("zones", i);
      alerts::Zone zone = ParseZone(zones[i], path, source);
      if (!ids.insert(zone.id).second) sim::FailAt(source, path + ".id", "duplicate zone id");
      config.zones.push_back(std::move(zone));
    }
  }
  if (site.Has("alerts")) config.rules = ParseAlertRules(site.Get("alerts"), "alerts", source);
  site.Done();
  return config;
}

SiteConfig ReadSiteConfig(const std::string& path) {
  const std::string text = ReadText(path, "--config");
  return ParseSiteConfig(text, path, fs::path(path).parent_path().string());
}

SiteConfig DemoSiteConfig() {
  SiteConfig config;
  config.name = "demo";
  config.source = SiteSource::kDemo;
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
