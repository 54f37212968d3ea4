// Issue 25 end to end: the demo site's first alert becomes an incident with a
// snapshot, a crop and a clip per camera that saw the track (cameras whose
// candidates association gave that track around the alert, from the bus),
// every medium decodable by OpenCV through GET .../media/{id}, ranges of the
// clip, the export archive complete (unpacked by the system's tar), and
// unknown ids / traversal refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "db/sha256.h"
#include "engine/alerts/alert_monitor.h"
#include "engine/core/atomic_file.h"
#include "server/app/demo_engine.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

TEST(Incidents, DemoAlertGivesSnapshotAndClipPerCameraThatSawTheTrack) {
  TestServer s;
  // Which cameras saw which track when (association's view, as the console draws it).
  std::mutex mutex;
  std::vector<std::tuple<double, std::string, TrackId>> seen;
  events::ScopedSubscription watch(s.bus, [&](const events::Event& e) {
    if (const auto* u = std::get_if<events::CandidateUpdate>(&e)) {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& camera : u->cameras)
        for (const auto& c : camera.candidates)
          if (c.track_id >= 0) seen.emplace_back(u->t, camera.camera, c.track_id);
    }
  });
  // One zone over the whole site: the first confirmed track alerts.
  alerts::Zone everywhere{"site", alerts::CylinderShape{{0, 0}, 5000}, -1000, 5000};
  everywhere.class_rule.unknown_min_score = 0;
  alerts::AlertMonitor monitor(s.bus, {}, {everywhere});
  DemoEngineOptions demo;
  demo.cameras = DemoCameras::kSimulated;  // its console renders are the evidence
  demo.speed = 2.0;
  auto engine = StartDemoEngine(s.bus, demo);
  HttpClient client(s.port());
  json incident;
  ASSERT_TRUE(WaitFor(
      [&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        for (const auto& i : client.Get("/api/v1/incidents", s.viewer).Json()) {
          if (i["media_count"].get<int>() > 0) {
            incident =
                client.Get("/api/v1/incidents/" + std::to_string(i["id"].get<int>()), s.viewer)
                    .Json();
            return true;
          }
        }
        return false;
      },
      std::chrono::milliseconds(60000)));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // every camera's media stored
  engine.reset();
  const std::int64_t id = incident["id"];
  incident = client.Get("/api/v1/incidents/" + std::to_string(id), s.viewer).Json();
  const TrackId track = incident["track_id"];
  ASSERT_GE(incident["alerts"].size(), 1u);
  const double alert_t = incident["alerts"][0]["t"];
  // Sightings of the track per camera within the clip's window (5 s either side).
  std::map<std::string, int> sightings;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [t, camera, track_id] : seen)
      if (track_id == track && std::abs(t - alert_t) <= 5.0) ++sightings[camera];
  }
  std::map<std::string, std::set<std::string>> kinds;  // camera -> kinds
  const fs::path dir = fs::path(SKYWATCH_TEST_TMP) / ("incidents_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& m : incident["media"]) {
    // The opening track's media (an incident of several tracks close
    // together has each one's).
    ASSERT_TRUE(m.contains("track_id")) << m.dump();
    if (m["track_id"] != track) continue;
    const std::string camera = m["camera"];
    const std::string kind = m["kind"];
    kinds[camera].insert(kind);
    const auto r = client.Get(m["url"].get<std::string>(), s.viewer);
    ASSERT_EQ(r.status, 200) << m.dump();
    EXPECT_EQ(r.content_type, m["content_type"].get<std::string>());
    EXPECT_EQ(db::Sha256Hex(r.body), m["sha256"].get<std::string>());
    if (kind == "clip") {
      const fs::path file = dir / (camera + ".webm");
      std::ofstream(file, std::ios::binary) << r.body;
      cv::VideoCapture video(file.string());
      ASSERT_TRUE(video.isOpened()) << camera;
      int frames = 0;
      cv::Mat f;
      while (video.read(f)) {
        ++frames;
        EXPECT_EQ(f.cols, m["width"].get<int>());
      }
      EXPECT_EQ(frames, m["frames"].get<int>()) << camera;
      EXPECT_GE(frames, 2)
          << camera;  // the demo renders 2 per wall second, fewer on a loaded machine
      EXPECT_EQ(m["content_type"], "video/webm");
    } else {
      const cv::Mat image =
          cv::imdecode(std::vector<uchar>(r.body.begin(), r.body.end()), cv::IMREAD_COLOR);
      ASSERT_FALSE(image.empty()) << camera << " " << kind;
      EXPECT_EQ(image.cols, m["width"].get<int>());
      EXPECT_EQ(image.rows, m["height"].get<int>());
    }
  }
  // Exactly the cameras that saw the track have media, each all three kinds.
  std::set<std::string> with_media;
  for (const auto& [camera, k] : kinds) {
    with_media.insert(camera);
    EXPECT_EQ(k, (std::set<std::string>{"clip", "crop", "snapshot"})) << camera;
  }
  // Media only of cameras that saw the track, and of every camera that saw
  // it steadily (a camera with a glimpse between two buffered frames may
  // have no boxed frame).
  EXPECT_GE(with_media.size(), 2u);
  for (const auto& camera : with_media) EXPECT_GT(sightings[camera], 0) << camera;
  for (const auto& [camera, n] : sightings)
    if (n >= 10) {
      EXPECT_TRUE(with_media.count(camera)) << camera << " saw it " << n << " times";
    }
  EXPECT_FALSE(incident["path"].empty());
  EXPECT_FALSE(incident["class_history"].empty());

  // A clip range: the same bytes as the whole.
  std::string clip_url;
  for (const auto& m : incident["media"])
    if (m["kind"] == "clip") clip_url = m["url"];
  const auto whole = client.Get(clip_url, s.viewer);
  const std::string part =
      RawExchange(s.port(), "GET " + clip_url + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                                s.viewer + "\r\nRange: bytes=-64\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(part), 206);
  EXPECT_EQ(part.substr(part.size() - 64), whole.body.substr(whole.body.size() - 64));

  // The export: one tar with incident.json and every medium, as the system's tar reads it.
  const auto exported = client.Get("/api/v1/incidents/" + std::to_string(id) + "/export", s.op);
  ASSERT_EQ(exported.status, 200);
  const fs::path tar = dir / "export.tar";
  std::ofstream(tar, std::ios::binary) << exported.body;
  ASSERT_EQ(std::system(("tar -xf " + tar.string() + " -C " + dir.string()).c_str()), 0);
  const fs::path root = dir / ("incident-" + std::to_string(id));
  const json doc = json::parse(ReadWholeFile((root / "incident.json").string()));
  ASSERT_EQ(doc["media"].size(), incident["media"].size());
  for (const auto& m : doc["media"]) {
    const std::string data = ReadWholeFile((root / m["file"].get<std::string>()).string());
    EXPECT_EQ(db::Sha256Hex(data), m["sha256"].get<std::string>());
  }
  EXPECT_EQ(doc["alerts"].size(), incident["alerts"].size());
  EXPECT_NE(doc["exported_by"].get<std::string>().find("test operator"), std::string::npos);
  EXPECT_TRUE(client.Get("/api/v1/incidents/" + std::to_string(id), s.viewer).Json()["exported"]);

  // Unknown ids and anything but a medium's id are refused.
  EXPECT_EQ(client.Get("/api/v1/incidents/123456", s.viewer).status, 404);
  EXPECT_EQ(
      client.Get("/api/v1/incidents/" + std::to_string(id) + "/media/999999", s.viewer).status,
      404);
  for (const std::string bad : {"..", "%2e%2e", "..%2f..%2fsky.db", "%2fetc%2fpasswd", "1.jpg"}) {
    const auto r =
        client.Get("/api/v1/incidents/" + std::to_string(id) + "/media/" + bad, s.viewer);
    EXPECT_EQ(r.status, 404) << bad;
    EXPECT_EQ(r.content_type, "application/json") << bad;
  }
}

}  // namespace
}  // namespace skywatch::server::testing
