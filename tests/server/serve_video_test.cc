// `skywatch serve --config site.json` on real frames: the "video" source on
// videos rendered by `skywatch simulate` (two UAVs crossing above three
// 384 px fisheye cameras, 4 s at 15 fps, every frame through the
// surveillance pipeline with the production detector: "realtime": false,
// because a real-time replay on the loaded CI machine drops frames and the
// result would depend on the load), checked through the
// REST API against the simulator's gt.csv; the camera images and the
// candidates with their tracks reach the API and the stream; and the
// "aravis" source on Aravis's in-process fake camera shows frames, health
// and images flowing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "engine/io/csv_io.h"
#include "tests/server/serve_process.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct Started {
  unsigned short port = 0;
  std::string token;
};

Started WaitUntilRunning(ServeProcess& serve, const std::string& db) {
  Started started;
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  if (listening.empty()) throw std::runtime_error("serve did not start: " + serve.err);
  started.port = static_cast<unsigned short>(std::stoi(listening[1]));
  if (serve.WaitFor(std::regex("zones watched")).empty())
    throw std::runtime_error("no engine: " + serve.err);
  std::ifstream(db + ".admin-token") >> started.token;
  return started;
}

// The crossing preset made small and fast: 384 px cameras (intrinsics
// scaled), 4 s at 15 fps, the two UAVs large (1133 mm) and low (20 m) so
// the detector sees them, no bird or lamp.
std::string SmallCrossingScenario(const fs::path& dir) {
  auto r = skywatch::testing::RunSkywatch({"simulate", "--print-preset", "crossing"});
  if (r.exit_code != 0) throw std::runtime_error(r.err);
  json s = json::parse(r.out);
  const double k = 0.375;
  for (auto& c : s["rig"]["cameras"]) {
    c["width"] = static_cast<int>(c["width"].get<int>() * k);
    c["height"] = static_cast<int>(c["height"].get<int>() * k);
    auto& in = c["intrinsics"];
    for (const char* f : {"fx", "fy"}) in[f] = in[f].get<double>() * k;
    for (const char* f : {"cx", "cy"}) in[f] = (in[f].get<double>() + 0.5) * k - 0.5;
  }
  s["duration_s"] = 4;
  s["frame_rate"] = 15;
  s["birds"] = json::array();
  s["lights"] = json::array();
  for (auto& u : s["uavs"]) {
    u["wheelbase_mm"] = 1133;
    for (auto& p : u["path"]["points"]) p[2] = 20;
    u["path"]["speed_mps"] = 6;
  }
  const std::string path = (dir / "crossing-small.json").string();
  std::ofstream(path) << s.dump();
  return path;
}

class ServeVideo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshDir("serve_video"));
    const auto r =
        skywatch::testing::RunSkywatch({"simulate", "--scenario", SmallCrossingScenario(*dir_),
                                        "--out", (*dir_ / "sim").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  // Writes <name>.json, a site on the rendered rig whose cameras read
  // `videos` (camera id -> file in the suite's folder, non-realtime), and
  // returns serve's arguments for it with the database DbOf(name).
  static std::vector<std::string> VideoSite(const std::string& name,
                                            const std::map<std::string, std::string>& videos) {
    json site = {{"name", name},
                 {"source", {{"type", "video"}, {"videos", videos}, {"realtime", false}}},
                 {"rig", "sim/rig.json"}};
    const fs::path config = *dir_ / (name + ".json");
    std::ofstream(config) << site.dump();
    return {"serve", "--config", config.string(), "--db", DbOf(name), "--listen", "127.0.0.1:0"};
  }
  static std::string DbOf(const std::string& name) { return (*dir_ / (name + ".db")).string(); }
  static fs::path* dir_;
};
fs::path* ServeVideo::dir_ = nullptr;

TEST_F(ServeVideo, ConfirmedTracksMatchTheSimulatorsTruthThroughTheApi) {
  const fs::path& d = *dir_;
  ServeProcess serve(VideoSite(
      "crossing", {{"cam1", "sim/cam1.avi"}, {"cam2", "sim/cam2.avi"}, {"cam3", "sim/cam3.avi"}}));
  const std::string db = DbOf("crossing");
  // The stream client connects as soon as the port is open: the engine
  // starts after that and needs > 1 s to confirm tracks.
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  ASSERT_FALSE(listening.empty()) << serve.err;
  const auto port = static_cast<unsigned short>(std::stoi(listening[1]));
  std::string token;
  for (int i = 0; i < 100 && token.empty(); ++i) {
    std::ifstream(db + ".admin-token") >> token;
    if (token.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  WsClient ws(port, "/api/v1/stream", token);
  const Started s{port, token};
  HttpClient client(s.port);

  // While the videos are processed: candidates associated to tracks on
  // the stream; then an image of every camera.
  std::set<std::string> associated_cameras;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (associated_cameras.size() < 3 && std::chrono::steady_clock::now() < end) {
    const auto m = ws.ReadType("candidates", std::chrono::seconds(2));
    if (!m) continue;
    for (const auto& cam : (*m)["cameras"]) {
      for (const auto& c : cam["candidates"]) {
        if (c.contains("track_id")) associated_cameras.insert(cam["camera"].get<std::string>());
      }
    }
  }
  EXPECT_EQ(associated_cameras.size(), 3u) << "cameras with a candidate on a track";
  for (const char* cam : {"cam1", "cam2", "cam3"}) {
    const auto image = client.Get(std::string("/api/v1/cameras/") + cam + "/image", s.token);
    ASSERT_EQ(image.status, 200) << cam;
    EXPECT_EQ(image.content_type, "image/jpeg");
    ASSERT_GT(image.body.size(), 2u);
    EXPECT_EQ(static_cast<unsigned char>(image.body[0]), 0xff);
    EXPECT_EQ(static_cast<unsigned char>(image.body[1]), 0xd8);
    EXPECT_EQ(std::string(image.raw["X-Source-Width"]), "384");
  }
  // Health names the three cameras with their frame rate.
  const auto health = client.Get("/api/v1/health").Json();
  ASSERT_TRUE(health.contains("cameras")) << health.dump();
  EXPECT_EQ(health["cameras"].size(), 3u) << health.dump();

  // After every video ended (health says so) and the store flushed, the
  // stored history against gt.csv.
  for (int i = 0; i < 100; ++i) {
    const auto h = client.Get("/api/v1/health").Json();
    bool ended = h.contains("cameras") && h["cameras"].size() == 3;
    for (const auto& c : h.value("cameras", json::array())) ended = ended && c["state"] == "ended";
    if (ended) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // > health period + flush
  const json points = client.Get("/api/v1/tracks/history?from=0&to=100", s.token).Json();
  std::map<FrameIndex, std::vector<GtRow>> truth;
  for (const GtRow& row : ReadGroundTruth((d / "sim" / "gt.csv").string()))
    truth[row.frame].push_back(row);
  std::map<int, int> points_per_track;
  double worst = 0, sum = 0;
  for (const auto& p : points) {
    const auto frame = static_cast<FrameIndex>(std::lround(p["t"].get<double>() * 15));
    ASSERT_TRUE(truth.count(frame)) << p.dump();
    double nearest = 1e9;
    for (const GtRow& g : truth[frame]) {
      nearest = std::min(nearest, std::hypot(p["position"][0].get<double>() - g.x,
                                             p["position"][1].get<double>() - g.y,
                                             p["position"][2].get<double>() - g.z));
    }
    worst = std::max(worst, nearest);
    sum += nearest;
    ++points_per_track[p["id"].get<int>()];
  }
  std::cout << "serve video: " << points.size() << " stored points on " << points_per_track.size()
            << " tracks, error to gt mean " << (points.empty() ? 0 : sum / points.size())
            << " m, max " << worst << " m\n";
  // Both UAVs, each one track for most of the 60 frames; every stored point
  // within 1 m of a UAV.
  EXPECT_EQ(points_per_track.size(), 2u);
  for (const auto& [id, n] : points_per_track) EXPECT_GE(n, 30) << "track " << id;
  EXPECT_LT(worst, 1.0);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
}

// Garbage frames (issue 20 "faults"): one recording cut in the middle (a
// disk that filled during a copy), one with a byte changed every 997 after
// the first 5 % (bit rot, a bad transfer: broken JPEGs inside the AVI).
// serve reads every camera to its end, keeps answering, and stops cleanly.
TEST_F(ServeVideo, TruncatedAndCorruptedRecordingsAreReadToTheirEnd) {
  const fs::path& d = *dir_;
  const auto read = [](const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  std::string cut = read(d / "sim" / "cam2.avi");
  std::string rotten = read(d / "sim" / "cam3.avi");
  ASSERT_GT(cut.size(), 100000u);
  cut.resize(cut.size() / 2);
  for (std::size_t i = rotten.size() / 20; i < rotten.size(); i += 997)
    rotten[i] = static_cast<char>(rotten[i] ^ 0x5a);
  std::ofstream(d / "cut.avi", std::ios::binary) << cut;
  std::ofstream(d / "rotten.avi", std::ios::binary) << rotten;
  ServeProcess serve(VideoSite(
      "garbage", {{"cam1", "sim/cam1.avi"}, {"cam2", "cut.avi"}, {"cam3", "rotten.avi"}}));
  const Started s = WaitUntilRunning(serve, DbOf("garbage"));
  HttpClient client(s.port);
  bool ended = false;
  for (int i = 0; i < 150 && !ended; ++i) {
    const json h = client.Get("/api/v1/health").Json();
    ended = h.value("cameras", json::array()).size() == 3;
    for (const auto& c : h.value("cameras", json::array())) ended = ended && c["state"] == "ended";
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(ended) << client.Get("/api/v1/health").body;
  EXPECT_EQ(client.Get("/api/v1/tracks", s.token).status, 200);
  EXPECT_EQ(client.Get("/api/v1/tracks/history?from=0&to=100", s.token).status, 200);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
  EXPECT_EQ(serve.err.find("terminate called"), std::string::npos) << serve.err;
}

TEST(ServeAravis, FakeCameraFramesHealthAndImagesFlow) {
  const auto d = FreshDir("serve_aravis");
  const std::string db = (d / "sky.db").string();
  std::ofstream(d / "rig.json") << R"({"version": 1, "cameras": [
    {"id": "cam1", "model": "pinhole", "width": 320, "height": 240,
     "intrinsics": {"fx": 300, "fy": 300, "cx": 160, "cy": 120},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})";
  std::ofstream(d / "site.json") << R"({
    "name": "fake gige",
    "source": {"type": "aravis", "cameras": {"cam1": "Fake_1"}, "fake_interface": true, "fps": 20,
               "exposure_us": 1500.5, "gain_db": 2},
    "rig": "rig.json"
  })";
  ServeProcess serve(
      {"serve", "--config", (d / "site.json").string(), "--db", db, "--listen", "127.0.0.1:0"});
  const Started s = WaitUntilRunning(serve, db);
  HttpClient client(s.port);
  json camera;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    const auto health = client.Get("/api/v1/health").Json();
    if (health.contains("cameras") && health["cameras"].size() == 1 &&
        health["cameras"][0]["fps"].get<double>() > 10) {
      camera = health["cameras"][0];
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_FALSE(camera.is_null()) << serve.err;
  std::cout << "serve aravis: " << camera.dump() << "\n";
  // What the camera accepted, as it reports it (whole microseconds).
  EXPECT_FALSE(serve
                   .WaitFor(std::regex("camera cam1 \\(Fake_1\\): Mono8 320x240, exposure 1500 us "
                                       "\\(asked 1500\\.5\\), GainRaw 2, free run at 20 Hz"))
                   .empty())
      << serve.err;
  EXPECT_EQ(camera["id"], "cam1");
  EXPECT_EQ(camera["state"], "ok");
  EXPECT_LT(camera["fps"].get<double>(), 25);  // the configured 20 Hz
  EXPECT_LT(camera["last_frame_age_s"].get<double>(), 1.0);
  const auto image = client.Get("/api/v1/cameras/cam1/image", s.token);
  ASSERT_EQ(image.status, 200);
  EXPECT_EQ(std::string(image.raw["X-Source-Width"]), "320");
  EXPECT_EQ(std::string(image.raw["X-Source-Height"]), "240");
  const auto metrics = client.Get("/api/v1/metrics", s.token).body;
  EXPECT_NE(metrics.find("skywatch_camera_fps{camera=\"cam1\"}"), std::string::npos);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
}

}  // namespace
}  // namespace skywatch::server::testing
