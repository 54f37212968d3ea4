// The live SAPIENT sensor node of `skywatch serve` (docs/c2.md "Live
// SAPIENT"; issue 19) against a stand-in fusion node written with protobufjs
// and the official BSI Flex 335 v2.0 .proto files (sapient_peer.cjs), on
// 127.0.0.1: the Registration, the RegistrationAck, StatusReports at the
// heartbeat period with every camera, DetectionReports whose positions,
// taken back to the site frame, agree with the stored tracks within 0.01 m,
// an Alert for a zone entry, TaskAcks for the peer's Tasks; the peer is
// killed and restarted: serve reconnects and registers again, only the
// outage's messages are lost, the engine's frame rate holds, /health says so.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "engine/c2/utc_time.h"
#include "engine/geo/site_frame.h"
#include "tests/server/serve_process.h"
#include "tests/server/test_client.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const GeodeticPoint kSite{51.1789, -1.8262, 100.0};

bool OnPath(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

// The peer: `node sapient_peer.cjs`, its stdout read line by line on a
// thread (it prints a line per message: it must never wait for us).
class Peer {
 public:
  explicit Peer(int port) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      const std::string script = std::string(SKYWATCH_C2_SCRIPTS) + "/sapient_peer.cjs";
      const std::string protos = std::string(SKYWATCH_SHARED_DIR) + "/reference/c2/sapient";
      const std::string p = std::to_string(port);
      ::execlp("node", "node", script.c_str(), SKYWATCH_WEB_DIR, protos.c_str(), p.c_str(),
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] {
      std::string pending;
      char buf[65536];
      for (ssize_t n; (n = ::read(fd_, buf, sizeof buf)) > 0;) {
        pending.append(buf, static_cast<std::size_t>(n));
        for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
          json line = json::parse(pending.substr(0, nl), nullptr, false);
          pending.erase(0, nl + 1);
          std::lock_guard<std::mutex> lock(mutex_);
          lines_.push_back(std::move(line));
        }
      }
    });
  }
  ~Peer() { Kill(); }
  void Kill() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::vector<json> Lines() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }
  // The port it listens on (waits for its first line).
  int Port(int timeout_ms = 10000) const {
    const auto end = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (Clock::now() < end) {
      for (const json& l : Lines())
        if (l.contains("listening")) return l["listening"].get<int>();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::thread reader_;
  mutable std::mutex mutex_;
  std::vector<json> lines_;
};

// The decoded messages of connection `conn`, of one content kind ("" all).
std::vector<json> Messages(const std::vector<json>& lines, int conn, const std::string& kind) {
  std::vector<json> out;
  for (const json& l : lines) {
    if (!l.contains("msg") || l["conn"] != conn) continue;
    if (kind.empty() || l["msg"]["content"] == kind) out.push_back(l);
  }
  return out;
}

double TimestampS(const json& msg) {
  return std::stod(msg["timestamp"]["seconds"].get<std::string>()) +
         msg["timestamp"].value("nanos", 0) * 1e-9;
}

json SapientOutput(const json& health) {
  for (const auto& o : health.at("c2"))
    if (o["kind"] == "sapient") return o;
  return nullptr;
}

// Decoded DetectionReports against the stored track points of the same
// track (track_info "track_id") and rig time (timestamp - epoch): the
// WGS84 location taken back to the site frame. Returns the worst error (m)
// and counts the reports matched.
double WorstPositionError(const std::vector<json>& reports, const json& history, double epoch_s,
                          int* matched) {
  std::map<std::pair<long, long>, Eigen::Vector3d> points;  // (id, t in us)
  for (const json& p : history) {
    const auto& x = p["position"];
    points[{p["id"].get<long>(), std::lround(p["t"].get<double>() * 1e6)}] = {
        x[0].get<double>(), x[1].get<double>(), x[2].get<double>()};
  }
  const geo::SiteFrame site(kSite);
  double worst = 0;
  *matched = 0;
  for (const json& r : reports) {
    const json& d = r["msg"]["detection_report"];
    long id = -1;
    for (const json& info : d["track_info"])
      if (info["type"] == "track_id") id = std::stol(info["value"].get<std::string>());
    const double t = TimestampS(r["msg"]) - epoch_s;
    // The epoch in /health has milliseconds: look within 2 ms.
    const auto lo = points.lower_bound({id, std::lround((t - 0.002) * 1e6)});
    if (lo == points.end() || lo->first.first != id ||
        std::abs(lo->first.second * 1e-6 - t) > 0.002)
      continue;
    const json& l = d["location"];
    EXPECT_EQ(l["coordinate_system"], "LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M");
    EXPECT_EQ(l["datum"], "LOCATION_DATUM_WGS84_E");
    const Eigen::Vector3d back =
        site.ToSite({l["y"].get<double>(), l["x"].get<double>(), l["z"].get<double>()});
    worst = std::max(worst, (back - lo->second).norm());
    ++*matched;
  }
  return worst;
}

TEST(SapientLive, DemoRegistersReportsAnswersTasksAndSurvivesAPeerRestart) {
  std::string missing;
  if (!OnPath("node")) missing = "node";
  if (!fs::exists(fs::path(SKYWATCH_WEB_DIR) / "node_modules" / "protobufjs"))
    missing += std::string(missing.empty() ? "" : ", ") + "web/node_modules/protobufjs";
  if (!missing.empty()) {
    if (SKYWATCH_C2_DECODERS_REQUIRED) FAIL() << "SAPIENT peer needs " << missing;
    GTEST_SKIP() << "SAPIENT peer needs " << missing << ": deploy/install-web-deps.sh";
  }
  const std::string dir = skywatch::testing::MakeTempDir("sapient-live");
  auto peer = std::make_unique<Peer>(0);
  const int port = peer->Port();
  ASSERT_GT(port, 0) << "the peer did not start";
  const std::string node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  const std::string config = dir + "/site.json";
  // A zone over the whole demo field: every track enters it (an Alert).
  std::ofstream(config) << R"({"source": {"type": "demo", "cameras": "simulated"},
    "zones": [{"id": "field", "type": "cylinder", "center": [0, 0], "radius": 200,
               "z_min": 0, "z_max": 200}],
    "c2": {"site": {"lat_deg": 51.1789, "lon_deg": -1.8262, "alt_m": 100},
           "outputs": [{"kind": "sapient", "address": "127.0.0.1:)"
                        << port << R"(", "node_id": ")" << node_id << R"(", "heartbeat_s": 1}]}})";
  const std::string db = dir + "/s.db";
  server::testing::ServeProcess serve(
      {"serve", "--config", config, "--db", db, "--listen", "127.0.0.1:0"});
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  ASSERT_FALSE(listening.empty()) << serve.err;
  server::testing::HttpClient http(static_cast<unsigned short>(std::stoi(listening[1])));
  std::string token;
  std::ifstream(db + ".admin-token") >> token;

  std::this_thread::sleep_for(std::chrono::milliseconds(6500));
  const json health = http.Get("/api/v1/health").Json();
  const double fps_before = health.value("fps", 0.0);
  std::set<std::string> cameras;
  for (const json& c : health["cameras"]) cameras.insert(c["id"].get<std::string>());
  ASSERT_FALSE(cameras.empty()) << health.dump();
  std::vector<json> lines = peer->Lines();
  for (const json& l : lines) EXPECT_FALSE(l.contains("error")) << l.dump();

  // Registration first, as the standard wants it.
  const auto all = Messages(lines, 1, "");
  ASSERT_FALSE(all.empty()) << serve.err;
  const json& reg = all[0]["msg"];
  ASSERT_EQ(reg["content"], "registration") << reg.dump();
  EXPECT_EQ(reg["node_id"], node_id);
  const json& r = reg["registration"];
  EXPECT_EQ(r["node_definition"][0]["node_type"], "NODE_TYPE_CAMERA");
  EXPECT_EQ(r["icd_version"], "BSI Flex 335 v2.0");
  EXPECT_EQ(r["status_definition"]["status_interval"]["units"], "TIME_UNITS_SECONDS");
  EXPECT_FLOAT_EQ(r["status_definition"]["status_interval"]["value"].get<float>(), 1.0f);
  std::set<std::string> declared;
  for (const json& s : r["status_definition"]["status_report"])
    declared.insert(s["type"].get<std::string>().substr(7));  // "camera <id>"
  EXPECT_EQ(declared, cameras);
  const json& detection_def = r["mode_definition"][0]["detection_definition"][0];
  EXPECT_EQ(detection_def["location_type"]["location_units"],
            "LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M");
  EXPECT_EQ(detection_def["velocity_type"]["enu_velocity_units"]["east_north_rate_units"],
            "SPEED_UNITS_MS");
  EXPECT_EQ(detection_def["detection_report"][0]["type"], "track_id");
  EXPECT_EQ(r["mode_definition"][0]["task"]["command"][0]["type"], "COMMAND_TYPE_REQUEST");
  EXPECT_FALSE(r["config_data"][0]["manufacturer"].get<std::string>().empty());

  // StatusReports: the heartbeat every second (those a Task asked for
  // aside), every camera in each; the first INFO_NEW.
  const auto statuses = Messages(lines, 1, "status_report");
  ASSERT_GE(statuses.size(), 4u);
  EXPECT_EQ(statuses[0]["msg"]["status_report"]["info"], "INFO_NEW");
  std::vector<double> heartbeat;
  for (const json& s : statuses) {
    std::set<std::string> reported;
    for (const json& st : s["msg"]["status_report"]["status"]) {
      const std::string v = st["status_value"];
      reported.insert(v.substr(7, v.find(':') - 7));  // "camera <id>: ok"
    }
    EXPECT_EQ(reported, cameras) << s.dump();
    heartbeat.push_back(TimestampS(s["msg"]));
  }
  int periods = 0;
  for (std::size_t i = 1; i < heartbeat.size(); ++i) {
    const double dt = heartbeat[i] - heartbeat[i - 1];
    if (dt > 0.5) {  // the requested status falls between two heartbeats
      EXPECT_NEAR(dt, 1.0, 0.35) << "heartbeat " << i;
      ++periods;
    }
  }
  EXPECT_GE(periods, 3);

  // TaskAcks: Status accepted, Reset and look_at rejected with a reason.
  std::map<std::string, json> acks;
  for (const json& a : Messages(lines, 1, "task_ack"))
    acks[a["msg"]["task_ack"]["task_id"].get<std::string>()] = a["msg"]["task_ack"];
  ASSERT_EQ(acks.size(), 3u) << serve.err;
  EXPECT_EQ(acks["01JFZ0000000000000000000S1"]["task_status"], "TASK_STATUS_ACCEPTED");
  for (const char* rejected : {"01JFZ0000000000000000000R2", "01JFZ0000000000000000000L3"}) {
    EXPECT_EQ(acks[rejected]["task_status"], "TASK_STATUS_REJECTED");
    ASSERT_TRUE(acks[rejected].contains("reason")) << acks[rejected].dump();
    EXPECT_FALSE(acks[rejected]["reason"][0].get<std::string>().empty());
  }

  // DetectionReports against the stored tracks; object ids stable per track.
  const auto reports = Messages(lines, 1, "detection_report");
  ASSERT_GE(reports.size(), 20u);
  std::map<std::string, std::string> object_of_track;
  for (const json& d : reports) {
    const json& report = d["msg"]["detection_report"];
    const std::string track = report["track_info"][0]["value"];
    const auto [it, inserted] = object_of_track.emplace(track, report["object_id"]);
    EXPECT_EQ(it->second, report["object_id"]) << "object id of track " << track << " changed";
    EXPECT_TRUE(std::regex_match(report["object_id"].get<std::string>(),
                                 std::regex("[0-7][0-9A-HJKMNP-TV-Z]{25}")));
  }
  const json sapient = SapientOutput(health);
  const auto epoch = c2::ParseUtcIso8601(sapient["epoch"].get<std::string>());
  ASSERT_TRUE(epoch.has_value()) << sapient.dump();
  const json history =
      http.Get("/api/v1/tracks/history?from=0&to=1000000&limit=100000", token).Json();
  int matched = 0;
  const double worst = WorstPositionError(reports, history, *epoch * 1e-9, &matched);
  EXPECT_GE(matched, static_cast<int>(reports.size()) * 9 / 10) << history.size();
  EXPECT_LT(worst, 0.01);

  // An Alert for the zone entry, linked to a track's object id.
  const auto alerts = Messages(lines, 1, "alert");
  ASSERT_FALSE(alerts.empty());
  const json& alert = alerts[0]["msg"]["alert"];
  EXPECT_EQ(alert["status"], "ALERT_STATUS_ACTIVE");
  ASSERT_TRUE(alert.contains("location")) << alert.dump();
  EXPECT_NE(alert["additional_information"].get<std::string>().find("zone=field"),
            std::string::npos);
  // Where the track was when it entered: inside the zone.
  const Eigen::Vector3d at = geo::SiteFrame(kSite).ToSite({alert["location"]["y"].get<double>(),
                                                           alert["location"]["x"].get<double>(),
                                                           alert["location"]["z"].get<double>()});
  EXPECT_LT(at.head<2>().norm(), 200.0);
  EXPECT_GT(at.z(), 0.0);
  EXPECT_LT(at.z(), 200.0);
  std::set<std::string> objects;
  for (const auto& [track, object] : object_of_track) objects.insert(object);
  EXPECT_EQ(objects.count(alert["associated_detection"][0]["object_id"].get<std::string>()), 1u)
      << alert.dump();
  EXPECT_EQ(sapient["session"], "registered");
  EXPECT_TRUE(sapient["connected"].get<bool>());
  // Lost so far: only the reports of the frame sets before the peer's
  // RegistrationAck came (a handshake of a few ms: a frame set or two).
  EXPECT_LT(sapient["lost"].get<int>(), 30) << sapient.dump();

  // The peer goes away for 3 s, then comes back on the same port.
  peer->Kill();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const json during = http.Get("/api/v1/health").Json();
  const json sapient_during = SapientOutput(during);
  EXPECT_FALSE(sapient_during["connected"].get<bool>()) << sapient_during.dump();
  EXPECT_GT(sapient_during["lost"].get<int>(), 0) << sapient_during.dump();
  EXPECT_GT(during.value("fps", 0.0), 0.7 * fps_before) << "the engine slowed during the outage";
  peer = std::make_unique<Peer>(port);
  ASSERT_EQ(peer->Port(), port);
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  const json after = SapientOutput(http.Get("/api/v1/health").Json());
  lines = peer->Lines();
  const auto again = Messages(lines, 1, "");
  ASSERT_FALSE(again.empty()) << "serve did not reconnect: " << after.dump();
  EXPECT_EQ(again[0]["msg"]["content"], "registration");
  EXPECT_GE(Messages(lines, 1, "detection_report").size(), 10u);
  EXPECT_GE(Messages(lines, 1, "status_report").size(), 2u);
  EXPECT_TRUE(after["connected"].get<bool>()) << after.dump();
  EXPECT_EQ(after["session"], "registered");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const json later = SapientOutput(http.Get("/api/v1/health").Json());
  EXPECT_EQ(later["lost"], after["lost"]) << "lost after the reconnect";
  EXPECT_GT(later["sent"].get<int>(), after["sent"].get<int>());
  EXPECT_EQ(later["dropped_frames"], 0);
  // The metrics say the same.
  const std::string metrics = http.Get("/api/v1/metrics", token).body;
  const std::string labels =
      "\\{output=\"0\",kind=\"sapient\",transport=\"tcp\",address=\"127\\.0\\.0\\.1:" +
      std::to_string(port) + "\"\\} ";
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(metrics, m, std::regex("skywatch_c2_connected" + labels + "(\\d+)")))
      << metrics;
  EXPECT_EQ(m[1], "1");
  ASSERT_TRUE(
      std::regex_search(metrics, m, std::regex("skywatch_c2_lost_total" + labels + "(\\d+)")));
  EXPECT_EQ(std::stoi(m[1]), later["lost"].get<int>());
  ASSERT_TRUE(
      std::regex_search(metrics, m, std::regex("skywatch_c2_sent_total" + labels + "(\\d+)")));
  EXPECT_GE(std::stoi(m[1]), later["sent"].get<int>());
  for (const json& l : peer->Lines()) EXPECT_FALSE(l.contains("error")) << l.dump();
  std::cout << "fps before " << fps_before << ", during the outage " << during.value("fps", 0.0)
            << "; worst position error " << worst << " m over " << matched << " reports; sapient "
            << later.dump() << "\n";
  peer.reset();
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
