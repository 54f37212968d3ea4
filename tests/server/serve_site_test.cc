// `skywatch serve` as a process with a site configuration: zones and alert
// rules from the config raise alerts on the demo source; bad configs exit 2
// with one stderr line; a SIGKILL during writes loses at most the last
// flush of track points and the database stays intact.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <thread>

#include "db/store.h"
#include "engine/core/error.h"
#include "server/app/site_config.h"
#include "server/app/site_engine.h"
#include "tests/server/serve_process.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string Write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

// A started `serve`: its port and admin token.
struct Started {
  unsigned short port = 0;
  std::string token;
};

Started WaitUntilServing(ServeProcess& serve, const std::string& db) {
  Started started;
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  if (listening.empty()) throw std::runtime_error("serve did not start: " + serve.err);
  started.port = static_cast<unsigned short>(std::stoi(listening[1]));
  if (serve.WaitFor(std::regex("zones watched")).empty()) {
    throw std::runtime_error("no engine: " + serve.err);
  }
  std::ifstream(db + ".admin-token") >> started.token;
  return started;
}

// Polls GET /alerts until an alert in `zone` arrives; the oldest such.
json WaitForAlert(HttpClient& client, const std::string& token, const std::string& zone,
                  double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    json oldest = nullptr;
    for (const auto& a : client.Get("/api/v1/alerts", token).Json()) {  // newest first
      if (a["zone"] == zone) oldest = a;
    }
    if (!oldest.is_null()) return oldest;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return nullptr;
}

// The demo with its rendered cameras (the real detector and classifier): the
// default rules alert on the drone the classifier calls a drone.
TEST(ServeSite, TheDemoSiteHasZonesThatRaiseAlerts) {
  const auto dir = FreshDir("serve_demo_zones");
  const std::string db = (dir / "sky.db").string();
  ServeProcess serve(
      {"serve", "--db", db, "--listen", "127.0.0.1:0", "--demo-cameras", "rendered"});
  const Started s = WaitUntilServing(serve, db);
  HttpClient client(s.port);
  const auto zones = client.Get("/api/v1/zones", s.token).Json();
  ASSERT_EQ(zones.size(), 2u) << zones.dump();
  // uav1 crosses "tower" about 3 s into the demo; the prediction comes first.
  const json alert = WaitForAlert(client, s.token, "tower", 15);
  ASSERT_FALSE(alert.is_null()) << serve.err;
  EXPECT_EQ(alert["acknowledged"], false);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
}

TEST(ServeSite, ConfigZonesAndRulesDriveTheAlerts) {
  const auto dir = FreshDir("serve_site");
  const std::string db = (dir / "sky.db").string();
  // One zone across uav1's first leg, (-30,-20,40) -> (40,-15,45) at 8 m/s
  // (it is at x = -15 after about 1.9 s); only the entry rule on.
  const std::string config = Write(dir / "site.json", R"({
    "version": 1,
    "name": "test field",
    "source": {"type": "demo", "cameras": "simulated"},
    "zones": [{"id": "gate", "type": "prism",
               "polygon": [[-15, -30], [5, -30], [5, 0], [-15, 0]], "z_min": 0, "z_max": 100}],
    "alerts": {"predict_horizon_s": 0, "loiter_s": 0}
  })");
  ServeProcess serve({"serve", "--config", config, "--db", db, "--listen", "127.0.0.1:0"});
  const Started s = WaitUntilServing(serve, db);
  EXPECT_NE(serve.err.find("site test field running"), std::string::npos) << serve.err;
  HttpClient client(s.port);
  const auto zones = client.Get("/api/v1/zones", s.token).Json();
  ASSERT_EQ(zones.size(), 1u);
  EXPECT_EQ(zones[0]["id"], "gate");
  const json alert = WaitForAlert(client, s.token, "gate", 15);
  ASSERT_FALSE(alert.is_null()) << serve.err;
  EXPECT_EQ(alert["kind"], "zone_entry");
  EXPECT_LT(alert["t"].get<double>(), 6.0);
  for (const auto& a : client.Get("/api/v1/alerts", s.token).Json()) {
    EXPECT_EQ(a["kind"], "zone_entry") << "the other rules are off";
  }
  // The stored track point at the alert's time is inside the gate.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // > one store flush
  const double t = alert["t"].get<double>();
  const auto point = client.Get("/api/v1/tracks/history?from=" + std::to_string(t - 1e-4) +
                                    "&to=" + std::to_string(t + 1e-4) +
                                    "&id=" + std::to_string(alert["track_id"].get<int>()),
                                s.token);
  ASSERT_EQ(point.status, 200);
  ASSERT_FALSE(point.Json().empty()) << point.body;
  const auto p = point.Json()[0]["position"];
  EXPECT_GE(p[0].get<double>(), -15);
  EXPECT_LE(p[0].get<double>(), 5);
  EXPECT_GE(p[1].get<double>(), -30);
  EXPECT_LE(p[1].get<double>(), 0);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
}

TEST(ServeSite, BadConfigsExit2WithOneLineNamingTheProblem) {
  const auto dir = FreshDir("serve_bad_site");
  const std::string db = (dir / "sky.db").string();
  const std::string rig = Write(dir / "rig.json", R"({"version": 1, "cameras": [
    {"id": "cam1", "model": "pinhole", "width": 640, "height": 480,
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})");
  Write(dir / "cam1.mp4", "not really a video, but a file");
  const std::string zone =
      R"({"id": "z", "type": "cylinder", "center": [0, 0], "radius": 5, "z_min": 0, "z_max": 9})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"source": {"type": "demo"},)", "invalid JSON"},
      {R"({"source": {"type": "demo"}, "zonez": []})", "zonez: unknown key"},
      {R"({"zones": []})", "missing required key 'source'"},
      {R"({"source": {"type": "webcam"}})", "source.type: expected \"demo\", \"video\""},
      {R"({"source": {"type": "demo"}, "rig": "rig.json"})", "rig: the demo source"},
      {R"({"source": {"type": "demo"}, "zones": [)" + zone + "," + zone + "]}",
       "zones[1].id: duplicate zone id"},
      {R"({"source": {"type": "demo"}, "zones": [{"id": "z", "type": "cylinder",
           "center": [0, 0], "radius": -5, "z_min": 0, "z_max": 9}]})",
       "zones[0]: zone 'z': radius must be > 0"},
      {R"({"source": {"type": "demo"}, "alerts": {"loiter_s": -1}})", "alerts.loiter_s"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}}})",
       "missing required key 'rig'"},
      {R"({"source": {"type": "video", "videos": {}}, "rig": "rig.json"})",
       "source.videos: no entry for camera cam1"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4", "cam9": "x.mp4"}},
           "rig": "rig.json"})",
       "source.videos.cam9: not a camera of the rig"},
      {R"({"source": {"type": "video", "videos": {"cam1": "gone.mp4"}}, "rig": "rig.json"})",
       "source.videos.cam1: no such file"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}}, "rig": "none.json"})",
       "rig: cannot read"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}}, "rig": {"cameras": 1}})",
       "cameras"},
      // Valid JSON, but the file is no video.
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}}, "rig": "rig.json"})",
       "source.videos.cam1: "},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}, "fps": -1},
           "rig": "rig.json"})",
       "source.fps"},
      {R"({"source": {"type": "demo", "cameras": "simulated"},
           "detector": {"adaptive_radius": true}})",
       "detector: the demo's simulated cameras simulate their detections"},
      {R"({"source": {"type": "demo", "cameras": "drawn"}})",
       "source.cameras: expected \"rendered\" or \"simulated\", found \"drawn\""},
      {R"({"source": {"type": "demo", "cameras": "rendered"},
           "detector": {"vibe": {"radius": 300}}})",
       "detector.vibe.radius: must be in [1, 255]"},
      {R"({"source": {"type": "demo", "cameras": "rendered"},
           "detector": {"modality": "thermal"}})",
       "detector.modality: the demo's rendered cameras are mono visible-light cameras"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
           "detector": {"adaptive_radius": "yes"}, "rig": "rig.json"})",
       "detector.adaptive_radius"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
           "detector": {"radius": 8}, "rig": "rig.json"})",
       "detector.radius: unknown key"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
           "detector": {"modality": "infrared"}, "rig": "rig.json"})",
       "detector.modality: expected \"auto\", \"visible\", \"thermal\" or \"mono-visible\", "
       "found \"infrared\""},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
           "detector": {"modality": {"cam1": 3}}, "rig": "rig.json"})",
       "detector.modality.cam1: expected \"auto\""},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
           "detector": {"modality": {"cam7": "thermal"}}, "rig": "rig.json"})",
       "detector.modality.cam7: not a camera of the rig"},
      // Aravis camera settings (docs/server.md "Aravis camera settings").
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "exposure_us": -5},
           "rig": "rig.json"})",
       "source.exposure_us: must be in [1"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "pixel_format": "YUV422"},
           "rig": "rig.json"})",
       "source.pixel_format: \"YUV422\" is not one of Mono8,"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "trigger": "sometimes"},
           "rig": "rig.json"})",
       "source.trigger: expected \"free_run\", \"software\" or \"hardware\""},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "trigger": "software"},
           "rig": "rig.json"})",
       "source.fps: the software trigger needs"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"},
           "trigger": {"mode": "hardware", "activation": "Sideways"}}, "rig": "rig.json"})",
       "source.trigger.activation: \"Sideways\" is not one of RisingEdge"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"},
           "trigger": {"mode": "software", "source": "Line1"}, "fps": 10}, "rig": "rig.json"})",
       "source.trigger.source: only for the hardware trigger"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"},
           "sync": {"mode": "frame_id"}}, "rig": "rig.json"})",
       "source.sync.mode: frame_id needs a shared trigger"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "fps": 50,
           "sync": {"tolerance_ms": 12}}, "rig": "rig.json"})",
       "source.sync.tolerance_ms: must be below half the frame period (10 ms at 50 fps)"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": {"device": "Fake_1", "gain": 3}}},
           "rig": "rig.json"})",
       "source.cameras.cam1.gain: unknown key"},
      {R"({"source": {"type": "aravis", "cameras": {"cam1": {"exposure_us": 300}}},
           "rig": "rig.json"})",
       "source.cameras.cam1: missing required key 'device'"},
      // The evidence section (docs/server.md "Evidence").
      {R"({"source": {"type": "demo"}, "evidence": {"retention": {"max_bytes": "20G"}}})",
       "evidence.retention.max_bytes: expected a number"},
      // C2 outputs (docs/c2.md "Live outputs"): each error names its field.
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 95, "lon_deg": 0, "alt_m": 0},
           "outputs": []}})",
       "c2.site.lat_deg: must be in [-90"},
      {R"({"source": {"type": "demo"}, "c2": {"outputs": []}})",
       "c2.site: the demo needs a site origin"},
      {R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}}, "rig": "rig.json",
           "c2": {"outputs": []}})",
       "c2.site: the rig has no site origin"},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "link16", "address": "127.0.0.1:1"}]}})",
       "c2.outputs[0].kind: expected \"cot\", \"sapient\" or \"asterix\", found \"link16\""},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "cot", "address": "localhost:6969"}]}})",
       "c2.outputs[0].address: 'localhost' is not an IPv4 address"},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "asterix", "address": "127.0.0.1:70000"}]}})",
       "c2.outputs[0].address: port must be in [1, 65535]"},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "sapient", "transport": "udp", "address": "127.0.0.1:5020"}]}})",
       "c2.outputs[0].transport: SAPIENT goes over \"tcp\" only"},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "sapient", "address": "127.0.0.1:5020", "node_id": "NODE-1"}]}})",
       "c2.outputs[0].node_id: must be a lower-case version-4 UUID"},
      {R"({"source": {"type": "demo"}, "c2": {"site": {"lat_deg": 51, "lon_deg": 0, "alt_m": 0},
           "outputs": [{"kind": "sapient", "address": "127.0.0.1:5020", "heartbeat_s": 0}]}})",
       "c2.outputs[0].heartbeat_s"},
  };
  int i = 0;
  for (const auto& [text, expected] : cases) {
    const std::string config = Write(dir / ("site" + std::to_string(i++) + ".json"), text);
    const auto [status, err] = RunToExit({"serve", "--config", config, "--db", db});
    EXPECT_EQ(status, 2) << text << "\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(expected), std::string::npos) << "expected '" << expected << "' in " << err;
    EXPECT_NE(err.find(config), std::string::npos) << "the file is named: " << err;
  }
  EXPECT_FALSE(fs::exists(db)) << "a bad config is refused before the database is opened";
}

// Runs `sql` on a database file opened read-only with SQLite directly,
// calling `row` for each result row.
template <typename Row>
void QueryDb(const std::string& path, const char* sql, Row&& row) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return;
  }
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr);
  while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) row(stmt);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

// The oldest and newest track point times and the point count in a database
// file; and its integrity check.
struct DbState {
  double min_t = -1;
  double max_t = -1;
  std::int64_t points = 0;
  std::string integrity;
};

DbState ReadDb(const std::string& path) {
  DbState state;
  QueryDb(path, "SELECT COUNT(*), MIN(t), MAX(t) FROM track_points", [&](sqlite3_stmt* s) {
    state.points = sqlite3_column_int64(s, 0);
    state.min_t = sqlite3_column_double(s, 1);
    state.max_t = sqlite3_column_double(s, 2);
  });
  QueryDb(path, "PRAGMA integrity_check", [&](sqlite3_stmt* s) {
    state.integrity += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  });
  return state;
}

// The "detector" section reaches every camera's detector options.
TEST(ServeSite, DetectorSectionSetsEveryCamerasDetector) {
  const auto dir = FreshDir("serve_site_detector");
  // cam2's rig entry says it is a mono visible camera, cam1's says nothing.
  Write(dir / "rig.json", R"({"version": 1, "cameras": [
    {"id": "cam1", "model": "pinhole", "width": 640, "height": 480,
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}},
    {"id": "cam2", "model": "pinhole", "width": 640, "height": 480, "modality": "mono-visible",
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [5,0,0]}}]})");
  Write(dir / "cam1.mp4", "a file");
  Write(dir / "cam2.mp4", "a file");
  auto parse = [&](const std::string& extra) {
    return ParseSiteConfig(
        R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4", "cam2": "cam2.mp4"}},)" +
            extra + R"( "rig": "rig.json"})",
        "site.json", dir.string());
  };
  EXPECT_FALSE(parse("").detector.options.vibe.adaptive_radius);
  EXPECT_TRUE(
      parse(R"("detector": {"adaptive_radius": true},)").detector.options.vibe.adaptive_radius);
  EXPECT_FALSE(parse(R"("detector": {},)").detector.options.vibe.adaptive_radius);
  // The cameras' modalities the site engine and edge run with (rig order):
  // detector.modality > the rig's > auto.
  using C = ModalityChoice;
  auto modalities = [&](const std::string& extra) {
    const SiteConfig site = parse(extra);
    return CameraModalities(site.rig, site.detector.modalities);
  };
  EXPECT_EQ(modalities(""), (std::vector<C>{C::kAuto, C::kMonoVisible}));
  EXPECT_EQ(modalities(R"("detector": {"modality": {}},)"),
            (std::vector<C>{C::kAuto, C::kMonoVisible}));
  EXPECT_EQ(modalities(R"("detector": {"modality": "thermal"},)"),
            (std::vector<C>{C::kThermal, C::kThermal}));
  EXPECT_EQ(modalities(R"("detector": {"modality": {"cam1": "visible"}},)"),
            (std::vector<C>{C::kVisible, C::kMonoVisible}));
  EXPECT_EQ(modalities(R"("detector": {"modality": {"cam2": "auto"}},)"),
            (std::vector<C>{C::kAuto, C::kAuto}));
}

// The demo source's cameras: simulated unless the config says "rendered";
// the rendered demo runs the real detector, so it takes a detector section.
TEST(ServeSite, DemoCamerasAreSimulatedByDefaultRenderedTakeADetector) {
  const SiteConfig plain = ParseSiteConfig(R"({"source": {"type": "demo"}})", "site.json", "");
  EXPECT_EQ(plain.demo_cameras, DemoCameras::kSimulated);
  EXPECT_EQ(DemoSiteConfig().demo_cameras, DemoCameras::kSimulated);
  const SiteConfig rendered =
      ParseSiteConfig(R"({"source": {"type": "demo", "cameras": "rendered"}})", "site.json", "");
  EXPECT_EQ(rendered.demo_cameras, DemoCameras::kRendered);
  const SiteConfig tuned = ParseSiteConfig(
      R"({"source": {"type": "demo", "cameras": "rendered"},
          "detector": {"adaptive_radius": true, "min_contrast": 5}})",
      "site.json", "");
  EXPECT_TRUE(tuned.detector.options.vibe.adaptive_radius);
  EXPECT_EQ(tuned.detector.options.min_contrast, 5);
}

// --demo-cameras is the built-in demo's (no --config): with a config it is
// refused, exit 2, before the database is opened.
TEST(ServeSite, DemoCamerasFlagIsRefusedWithAConfig) {
  const auto dir = FreshDir("serve_site_demo_cameras_flag");
  const std::string db = (dir / "sky.db").string();
  const std::string config = Write(dir / "site.json", R"({"source": {"type": "demo"}})");
  const auto [status, err] =
      RunToExit({"serve", "--config", config, "--db", db, "--demo-cameras", "simulated"});
  EXPECT_EQ(status, 2) << err;
  EXPECT_NE(err.find("--demo-cameras: only for the built-in demo"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(db));
}

// Every DetectorOptions field is one key of the "detector" section, under its
// own name and nested as the struct is; none given: the struct's defaults.
TEST(ServeSite, DetectorSectionMapsOneToOneOntoDetectorOptions) {
  const auto dir = FreshDir("serve_site_detector_options");
  Write(dir / "rig.json", R"({"version": 1, "cameras": [
    {"id": "cam1", "model": "pinhole", "width": 640, "height": 480,
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})");
  Write(dir / "cam1.mp4", "a file");
  auto parse = [&](const std::string& detector) {
    return ParseSiteConfig(R"({"source": {"type": "video", "videos": {"cam1": "cam1.mp4"}},
        "detector": )" + detector +
                               R"(, "rig": "rig.json"})",
                           "site.json", dir.string())
        .detector.options;
  };
  const DetectorOptions defaults;
  const DetectorOptions none = parse("{}");
  EXPECT_EQ(none.vibe.radius, defaults.vibe.radius);
  EXPECT_EQ(none.vibe.bootstrap_window_px, defaults.vibe.bootstrap_window_px);
  EXPECT_EQ(none.temporal.confirm_hits, defaults.temporal.confirm_hits);
  EXPECT_EQ(none.regions.min_area_px, defaults.regions.min_area_px);
  EXPECT_EQ(none.min_contrast, defaults.min_contrast);
  EXPECT_EQ(none.use_temporal_filter, defaults.use_temporal_filter);
  EXPECT_FALSE(none.point_targets.enabled);

  // Every field set to a value other than its default.
  const DetectorOptions d = parse(R"({
      "vibe": {"num_samples": 24, "radius": 18, "min_matches": 3, "subsampling": 8,
               "propagate": false, "absorb_after_frames": 60, "adaptive_radius": true,
               "radius_window": 0.25, "min_radius": 5, "radius_per_sigma": 3.5,
               "radius_refresh_frames": 8, "bootstrap_window_px": 0, "bootstrap_frames": 4,
               "seed": 7},
      "regions": {"merge_gap_px": 2.5, "merge_gap_rel": 0.25, "min_area_px": 3,
                  "max_size_fraction": 0.1, "max_elongation": 6, "max_components": 2000},
      "temporal": {"window": 7, "confirm_hits": 4, "max_misses": 2, "gate_px": 5,
                   "gate_rel": 0.5, "max_incoherence": 0.3, "hold_frames": 300,
                   "hold_travel_rel": 1.5},
      "point_targets": {"enabled": true, "min_sigma": 5, "min_step": 6, "isolation_px": 3,
                        "novelty": 0.25},
      "colour": "mono", "median_size": 5, "reinit_foreground_fraction": 0.4,
      "warmup_frames": 2, "min_contrast": 3.5, "ring_px": 5, "ring_rel": 0.75,
      "noise_floor": 1.5, "ghost_ratio": 0.8, "use_temporal_filter": false})");
  EXPECT_EQ(d.vibe.num_samples, 24);
  EXPECT_EQ(d.vibe.radius, 18);
  EXPECT_EQ(d.vibe.min_matches, 3);
  EXPECT_EQ(d.vibe.subsampling, 8);
  EXPECT_FALSE(d.vibe.propagate);
  EXPECT_EQ(d.vibe.absorb_after_frames, 60);
  EXPECT_TRUE(d.vibe.adaptive_radius);
  EXPECT_EQ(d.vibe.radius_window, 0.25);
  EXPECT_EQ(d.vibe.min_radius, 5);
  EXPECT_EQ(d.vibe.radius_per_sigma, 3.5);
  EXPECT_EQ(d.vibe.radius_refresh_frames, 8);
  EXPECT_EQ(d.vibe.bootstrap_window_px, 0);
  EXPECT_EQ(d.vibe.bootstrap_frames, 4);
  EXPECT_EQ(d.vibe.seed, 7u);
  EXPECT_EQ(d.regions.merge_gap_px, 2.5);
  EXPECT_EQ(d.regions.merge_gap_rel, 0.25);
  EXPECT_EQ(d.regions.min_area_px, 3);
  EXPECT_EQ(d.regions.max_size_fraction, 0.1);
  EXPECT_EQ(d.regions.max_elongation, 6);
  EXPECT_EQ(d.regions.max_components, 2000);
  EXPECT_EQ(d.temporal.window, 7);
  EXPECT_EQ(d.temporal.confirm_hits, 4);
  EXPECT_EQ(d.temporal.max_misses, 2);
  EXPECT_EQ(d.temporal.gate_px, 5);
  EXPECT_EQ(d.temporal.gate_rel, 0.5);
  EXPECT_EQ(d.temporal.max_incoherence, 0.3);
  EXPECT_EQ(d.temporal.hold_frames, 300);
  EXPECT_EQ(d.temporal.hold_travel_rel, 1.5);
  EXPECT_TRUE(d.point_targets.enabled);
  EXPECT_EQ(d.point_targets.min_sigma, 5);
  EXPECT_EQ(d.point_targets.min_step, 6);
  EXPECT_EQ(d.point_targets.isolation_px, 3);
  EXPECT_EQ(d.point_targets.novelty, 0.25);
  EXPECT_EQ(d.colour, ColourMode::kMono);
  EXPECT_EQ(d.median_size, 5);
  EXPECT_EQ(d.reinit_foreground_fraction, 0.4);
  EXPECT_EQ(d.warmup_frames, 2);
  EXPECT_EQ(d.min_contrast, 3.5);
  EXPECT_EQ(d.ring_px, 5);
  EXPECT_EQ(d.ring_rel, 0.75);
  EXPECT_EQ(d.noise_floor, 1.5);
  EXPECT_EQ(d.ghost_ratio, 0.8);
  EXPECT_FALSE(d.use_temporal_filter);

  // Strict: the error names the field's path (ranges: DetectorOptions::Check()).
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"vibe": {"radius": 300}})", "site.json: detector.vibe.radius: must be in [1, 255]"},
      {R"({"vibe": {"radius": 2.5}})", "site.json: detector.vibe.radius: expected an integer"},
      {R"({"vibe": {"radiuz": 8}})", "site.json: detector.vibe.radiuz: unknown key"},
      {R"({"regions": {"min_area_px": 0}})",
       "site.json: detector.regions.min_area_px: must be >= 1"},
      {R"({"temporal": {"confirm_hits": 9}})",
       "site.json: detector.temporal.confirm_hits: must be in [1, window]"},
      {R"({"temporal": []})", "site.json: detector.temporal: expected an object, found array"},
      {R"({"point_targets": {"novelty": 2}})",
       "site.json: detector.point_targets.novelty: must be in [0, 1]"},
      {R"({"median_size": 4})", "site.json: detector.median_size: must be 1 (off), 3 or 5"},
      {R"({"use_temporal_filter": 1})",
       "site.json: detector.use_temporal_filter: expected true or false, found number"},
      {R"({"colour": "grey"})",
       "site.json: detector.colour: expected \"auto\", \"mono\" or \"colour\", found \"grey\""},
      {R"({"adaptive_radius": true, "vibe": {"adaptive_radius": true}})",
       "site.json: detector.adaptive_radius: give it here or in vibe, not both"}};
  for (const auto& [detector, message] : bad) {
    try {
      parse(detector);
      ADD_FAILURE() << detector << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), message) << detector;
    }
  }
}

TEST(ServeSite, Kill9DuringWritesKeepsTheHistoryAndTheDatabase) {
  const auto dir = FreshDir("serve_kill9");
  const std::string db = (dir / "sky.db").string();
  double live_t = 0;
  std::int64_t stored_before = 0;
  std::int64_t alerts_before = 0;
  {
    ServeProcess serve(
        {"serve", "--db", db, "--listen", "127.0.0.1:0", "--demo-cameras", "simulated"});
    const Started s = WaitUntilServing(serve, db);
    HttpClient client(s.port);
    // Let it store a few seconds of tracks, then kill it mid-stream.
    ASSERT_TRUE(WaitFor(
        [&] {
          const auto h = client.Get("/api/v1/health").Json();
          return h.contains("store") && h["store"]["written_points"].get<std::int64_t>() > 200;
        },
        std::chrono::seconds(15)))
        << serve.err;
    alerts_before = static_cast<std::int64_t>(client.Get("/api/v1/alerts", s.token).Json().size());
    stored_before =
        client.Get("/api/v1/health").Json()["store"]["written_points"].get<std::int64_t>();
    for (const auto& track : client.Get("/api/v1/tracks", s.token).Json()) {
      live_t = std::max(live_t, track["t"].get<double>());
    }
    ::kill(serve.pid, SIGKILL);
    int status = 0;
    ::waitpid(serve.pid, &status, 0);
    serve.pid = -1;
    ASSERT_TRUE(WIFSIGNALED(status));
  }
  const DbState after_kill = ReadDb(db);
  EXPECT_EQ(after_kill.integrity, "ok");
  EXPECT_GE(after_kill.points, stored_before);
  // Points are committed every 0.2 s: at most the last second is missing.
  EXPECT_GE(after_kill.max_t, live_t - 1.0) << "live " << live_t;
  std::cout << "kill -9: " << after_kill.points << " points stored, newest t " << after_kill.max_t
            << " s, newest live t " << live_t << " s\n";

  // The restarted server opens the file, keeps the token, serves the history.
  ServeProcess serve(
      {"serve", "--db", db, "--listen", "127.0.0.1:0", "--demo-cameras", "simulated"});
  const Started s = WaitUntilServing(serve, db);
  HttpClient client(s.port);
  const auto history = client.Get("/api/v1/tracks/history?from=0&to=1e9", s.token);
  ASSERT_EQ(history.status, 200) << serve.err;
  EXPECT_GE(static_cast<std::int64_t>(history.Json().size()), after_kill.points);
  EXPECT_GE(static_cast<std::int64_t>(client.Get("/api/v1/alerts", s.token).Json().size()),
            alerts_before);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
  EXPECT_EQ(ReadDb(db).integrity, "ok");
}

// The "history" section's retention runs in serve: with points thinned to one
// a second after 4 s and deleted after 8 s (rig clock), passes every second,
// the demo's history keeps only its last seconds, the older ones thinned.
// The defaults (24 h, 30 days) would keep every point of the run.
TEST(ServeSite, HistorySectionBoundsTheStoredTrackHistory) {
  const auto dir = FreshDir("serve_site_history");
  const std::string db = (dir / "sky.db").string();
  const std::string config = Write(dir / "site.json", R"({
    "source": {"type": "demo", "cameras": "simulated"},
    "history": {"thin_after_s": 4, "thin_interval_s": 1, "delete_after_s": 8, "every_s": 1}
  })");
  ServeProcess serve(
      {"serve", "--config", config, "--db", db, "--listen", "127.0.0.1:0", "--demo-speed", "2"});
  const Started s = WaitUntilServing(serve, db);
  HttpClient client(s.port);
  // 20 s of rig time: the first 12 s are past the deletion age.
  ASSERT_TRUE(WaitFor(
      [&] {
        for (const auto& track : client.Get("/api/v1/tracks", s.token).Json()) {
          if (track["t"].get<double>() > 20) return true;
        }
        return false;
      },
      std::chrono::seconds(60)))
      << serve.err;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // one more pass
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
  const DbState state = ReadDb(db);
  ASSERT_GT(state.points, 0);
  EXPECT_GT(state.max_t, 20);
  // The last pass ran at most 1 s of wall time (2 s of rig time) and one
  // flush before the newest point: nothing older than 8 + 3 s is left.
  EXPECT_GE(state.min_t, state.max_t - 11) << "min " << state.min_t << " max " << state.max_t;
  // Per track: points and distinct whole seconds with them, summed.
  const auto points_and_seconds = [&](const std::string& where) {
    std::pair<std::int64_t, std::int64_t> sum{0, 0};
    const std::string sql =
        "SELECT COUNT(*), COUNT(DISTINCT CAST(t AS INTEGER)) FROM track_points WHERE " + where +
        " GROUP BY track_id";
    QueryDb(db, sql.c_str(), [&](sqlite3_stmt* q) {
      sum.first += sqlite3_column_int64(q, 0);
      sum.second += sqlite3_column_int64(q, 1);
    });
    return sum;
  };
  // Points older than 4 + 3 s: at most one per track per second (two where a
  // second straddles a pass), against one per frame set (15 Hz) for the
  // newest.
  const auto [old_points, old_seconds] =
      points_and_seconds("t < " + std::to_string(state.max_t - 7));
  ASSERT_GT(old_seconds, 0) << "thinned points are kept";
  EXPECT_LE(old_points, 2 * old_seconds);
  const auto [new_points, new_seconds] =
      points_and_seconds("t > " + std::to_string(state.max_t - 3));
  EXPECT_GE(new_points, 5 * new_seconds) << "the newest points are not thinned";
}

}  // namespace
}  // namespace skywatch::server::testing
