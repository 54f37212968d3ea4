// The browser calibration wizard on a configured site, with real
// components: `skywatch simulate` renders the calibration-flight preset
// shortened (four 1024 px fisheyes, 2 fps x 20 s, FFV1 videos), the site
// config has those videos and a rig of intrinsics only (no poses: an
// uncalibrated site), `skywatch serve --config` runs as a process, and the
// wizard's API is walked over HTTP: cameras, baselines, flight, solve,
// review, save. The saved active layout is checked against the simulator's
// rig.json; a restart then runs the surveillance engine on that layout. And
// bad `calibration` sections exit 2 with one line naming file and field.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "engine/io/rig_io.h"
#include "tests/server/layout_truth.h"
#include "tests/server/serve_process.h"
#include "tests/server/server_fixture.h"
#include "tests/server/test_client.h"

namespace skywatch::server::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using http::verb;

class ServeCalibration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshDir("serve_calibration"));
    const fs::path& d = *dir_;
    auto r = skywatch::testing::RunSkywatch({"simulate", "--print-preset", "calibration-flight"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    json s = json::parse(r.out);
    s["frame_rate"] = 2;
    s["duration_s"] = 20;
    std::ofstream(d / "flight.json") << s.dump();
    r = skywatch::testing::RunSkywatch(
        {"simulate", "--scenario", (d / "flight.json").string(), "--out", (d / "sim").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The site's rig: the simulator's intrinsics, no poses.
    std::ifstream truth(d / "sim" / "rig.json");
    json rig = json::parse(truth);
    for (auto& c : rig["cameras"]) c.erase("pose");
    std::ofstream(d / "intrinsics.json") << rig.dump(2);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* ServeCalibration::dir_ = nullptr;

// A video site on the rendered cameras; cam1's surveillance video is
// cam2's (any video opens), its flight recording is named in the
// `calibration` section: a flight read from the wrong one would not solve.
std::string VideoSite(const fs::path& d) {
  const std::string path = (d / "site.json").string();
  std::ofstream(path) << R"({
    "name": "field",
    "source": {"type": "video", "realtime": false,
               "videos": {"cam1": "sim/cam2.avi", "cam2": "sim/cam2.avi",
                          "cam3": "sim/cam3.avi", "cam4": "sim/cam4.avi"}},
    "rig": "intrinsics.json",
    "calibration": {"flights": {"cam1": "sim/cam1.avi"}, "target_correspondences": 35}
  })";
  return path;
}

struct Serve {
  Serve(const std::string& config, const std::string& db)
      : process({"serve", "--config", config, "--db", db, "--listen", "127.0.0.1:0"}) {
    const auto listening =
        process.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
    if (listening.empty()) throw std::runtime_error("serve did not start: " + process.err);
    port = static_cast<unsigned short>(std::stoi(listening[1]));
    if (process.WaitFor(std::regex("zones watched")).empty())
      throw std::runtime_error("serve did not finish starting: " + process.err);
    std::ifstream(db + ".admin-token") >> token;
    client = std::make_unique<HttpClient>(port);
  }
  HttpResult Call(verb method, const std::string& path, const json& body = nullptr) {
    return client->Request(method, "/api/v1/calibration" + path, token,
                           body.is_null() ? "" : body.dump());
  }
  ServeProcess process;
  unsigned short port = 0;
  std::string token;
  std::unique_ptr<HttpClient> client;
};

TEST_F(ServeCalibration, WizardOnAVideoSiteSavesTheSimulatorsLayoutAndTheEngineRunsOnIt) {
  const fs::path& d = *dir_;
  const std::string db = (d / "sky.db").string();
  const auto start = std::chrono::steady_clock::now();
  json saved_rig;
  {
    Serve serve(VideoSite(d), db);
    EXPECT_NE(serve.process.err.find("site field not calibrated (camera cam1 has no pose)"),
              std::string::npos)
        << serve.process.err;

    // Step 1: the site config's cameras with their stored intrinsics.
    auto r = serve.Call(verb::get, "");
    ASSERT_EQ(r.status, 200) << r.body;
    const json state = r.Json();
    EXPECT_EQ(state["step"], "cameras");
    ASSERT_EQ(state["site_cameras"].size(), 4u);
    EXPECT_EQ(state["site_cameras"][0]["id"], "cam1");
    EXPECT_EQ(state["site_cameras"][0]["width"], 1024);
    EXPECT_FALSE(state["demo_chessboards"].get<bool>());
    ASSERT_EQ(
        serve.Call(verb::put, "/cameras", {{"cameras", {"cam1", "cam2", "cam3", "cam4"}}}).status,
        200);
    // Step 2: the preset's mounts are 12 m apart, measured with 1 cm errors.
    ASSERT_EQ(serve
                  .Call(verb::put, "/baselines",
                        {{"baselines",
                          {{{"a", "cam1"}, {"b", "cam2"}, {"distance_m", 12.01}},
                           {{"a", "cam1"}, {"b", "cam3"}, {"distance_m", 11.99}}}}})
                  .status,
              200);

    // Step 3: the flight, read from the recordings.
    r = serve.Call(verb::post, "/flight");
    ASSERT_EQ(r.status, 202) << r.body;
    ASSERT_TRUE(
        WaitFor([&] { return serve.Call(verb::get, "/flight").Json()["status"] != "running"; },
                std::chrono::seconds(120)));
    const json flight = serve.Call(verb::get, "/flight").Json();
    ASSERT_EQ(flight["status"], "done") << flight.dump();
    for (const auto& c : flight["cameras"]) {
      EXPECT_EQ(c["frames"], 40) << c.dump();
      EXPECT_GE(c["spots"].get<int>(), 20) << c.dump();
    }
    EXPECT_GE(flight["coverage"]["correspondences"].get<int>(), 35);
    EXPECT_TRUE(flight["coverage"]["enough"].get<bool>());

    // Step 4 and 5: solve, review.
    ASSERT_EQ(serve.Call(verb::post, "/solve").status, 202);
    ASSERT_TRUE(
        WaitFor([&] { return serve.Call(verb::get, "").Json()["solve"]["status"] != "running"; },
                std::chrono::seconds(120)));
    r = serve.Call(verb::get, "/review");
    ASSERT_EQ(r.status, 200) << r.body;
    const json review = r.Json();  // named: a range-for over a temporary's member dangles
    for (const auto& c : review.at("cameras")) {
      EXPECT_TRUE(c["calibrated"].get<bool>()) << c.dump();
      EXPECT_LT(c["reprojection_rms_px"].get<double>(), 0.1);
    }

    // Step 6: save; the active layout is the simulator's (camera 1's frame).
    r = serve.Call(verb::post, "/save");
    ASSERT_EQ(r.status, 200) << r.body;
    const auto active = serve.client->Get("/api/v1/rig", serve.token);
    ASSERT_EQ(active.status, 200);
    saved_rig = json::parse(active.body);
    const Rig rig = ParseRig(active.body, "GET /rig");
    std::ifstream truth_file(d / "sim" / "rig.json");
    const Rig truth = ParseRig(
        std::string(std::istreambuf_iterator<char>(truth_file), std::istreambuf_iterator<char>()),
        "rig.json");
    ASSERT_EQ(rig.cameras.size(), 4u);
    for (std::size_t c = 0; c < 4; ++c) {
      ASSERT_EQ(rig.cameras[c].id, truth.cameras[c].id);
      EXPECT_EQ(rig.cameras[c].camera.params(), truth.cameras[c].camera.params());
    }
    const auto error = LayoutErrorAgainstTruth(rig, truth, 12.0);
    EXPECT_LT(error.max_rotation_deg, 0.05);
    EXPECT_LT(error.max_centre_fraction, 0.005);
    std::printf(
        "wizard on a video site: %d correspondences, max rotation error %.4f deg, max centre "
        "error %.3f %% of 12 m, walk %.1f s\n",
        flight["coverage"]["correspondences"].get<int>(), error.max_rotation_deg,
        100 * error.max_centre_fraction,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    EXPECT_EQ(serve.process.Stop(SIGTERM), 0) << serve.process.err;
  }

  // The next start runs the engine on the saved layout, not the config's.
  Serve again(VideoSite(d), db);
  EXPECT_TRUE(std::regex_search(
      again.process.err, std::regex("layout: the active layout version \\d+ \\(.*calibration "
                                    "wizard\\)")))
      << again.process.err;
  EXPECT_NE(again.process.err.find("site field running (video source"), std::string::npos)
      << again.process.err;
  EXPECT_EQ(json::parse(again.client->Get("/api/v1/rig", again.token).body), saved_rig);
  EXPECT_EQ(again.process.Stop(SIGTERM), 0) << again.process.err;
}

// cam1 and cam2 of `width` x `height`, intrinsics only (no poses).
json TwoCameraRig(int width, int height) {
  json rig = {{"cameras", json::array()}};
  for (const char* id : {"cam1", "cam2"}) {
    rig["cameras"].push_back({{"id", id},
                              {"model", "kannala_brandt"},
                              {"width", width},
                              {"height", height},
                              {"intrinsics",
                               {{"fx", width / 3.0},
                                {"fy", width / 3.0},
                                {"cx", width / 2.0},
                                {"cy", height / 2.0},
                                {"k", {0, 0, 0, 0}}}}});
  }
  return rig;
}

// An Aravis site without poses: step 1 lists the cameras Aravis finds (its
// in-process Fake camera) with the site camera configured on each, and a
// live flight is refused with the advice to record it.
TEST(ServeCalibrationAravis, Step1ListsTheDiscoveredCamerasAndALiveFlightIsRefused) {
  const fs::path d = FreshDir("serve_calibration_aravis");
  std::ofstream(d / "rig.json") << TwoCameraRig(320, 240).dump();
  std::ofstream(d / "site.json") << R"({"name": "fake", "rig": "rig.json",
    "source": {"type": "aravis", "cameras": {"cam1": "Fake_1", "cam2": "Elsewhere_2"},
               "fake_interface": true}})";
  Serve serve((d / "site.json").string(), (d / "sky.db").string());
  json state = serve.Call(verb::get, "").Json();
  const json& found = state["discovered_cameras"];
  ASSERT_TRUE(found.is_array()) << state.dump();
  const auto fake =
      std::find_if(found.begin(), found.end(), [](const json& c) { return c["id"] == "Fake_1"; });
  ASSERT_NE(fake, found.end()) << found.dump();
  EXPECT_EQ((*fake)["camera"], "cam1");
  EXPECT_FALSE((*fake)["model"].get<std::string>().empty()) << fake->dump();
  for (const json& c : found) {
    if (c["id"] != "Fake_1") {
      EXPECT_TRUE(c["camera"].is_null()) << c.dump();
    }
  }

  ASSERT_EQ(serve.Call(verb::put, "/cameras", {{"cameras", {"cam1", "cam2"}}}).status, 200);
  ASSERT_EQ(serve.Call(verb::post, "/flight").status, 202);
  ASSERT_TRUE(
      WaitFor([&] { return serve.Call(verb::get, "/flight").Json()["status"] != "running"; },
              std::chrono::seconds(20)));
  state = serve.Call(verb::get, "").Json();
  EXPECT_EQ(state["flight"]["status"], "failed");
  EXPECT_EQ(state["error"],
            "lamp flight: cam1: no flight recording: a live flight of Aravis cameras is not "
            "supported yet; record the flight and name it in the site config's "
            "calibration.flights.cam1");
  EXPECT_EQ(serve.process.Stop(SIGTERM), 0) << serve.process.err;
  fs::remove_all(d);
}

// Bad `calibration` sections: refused while the config is read, before any
// video is opened or the database created (so empty files stand in for the
// videos, and the rig is two cameras).
class BadCalibrationConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("bad_calibration_config");
    for (const char* id : {"cam1", "cam2"}) {
      std::ofstream(dir_ / (std::string(id) + ".avi"));
    }
    std::ofstream(dir_ / "rig.json") << TwoCameraRig(640, 480).dump();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `site`: the config's keys after "name".
  void ExpectRefused(const std::string& site, const std::string& message) {
    const std::string path = (dir_ / "bad.json").string();
    std::ofstream(path) << R"({"name": "bad", )" << site << "}";
    const auto [code, err] = RunToExit(
        {"serve", "--config", path, "--db", (dir_ / "bad.db").string(), "--listen", "127.0.0.1:0"});
    EXPECT_EQ(code, 2) << err;
    EXPECT_EQ(err, "skywatch: " + path + ": " + message + "\n");
    EXPECT_FALSE(fs::exists(dir_ / "bad.db")) << "the config is checked before the database opens";
  }
  fs::path dir_;
};

TEST_F(BadCalibrationConfig, Exit2NamingFileAndField) {
  const std::string video =
      R"("source": {"type": "video", "videos": {"cam1": "cam1.avi", "cam2": "cam2.avi"}},
         "rig": "rig.json", "calibration": )";
  ExpectRefused(video + R"({"flights": {"cam9": "cam1.avi"}})",
                "calibration.flights.cam9: not a camera of the rig");
  ExpectRefused(
      video + R"({"flights": {"cam2": "missing.avi"}})",
      "calibration.flights.cam2: no such file or folder " + (dir_ / "missing.avi").string());
  ExpectRefused(video + R"({"flights": {"cam2": 3}})",
                "calibration.flights.cam2: expected a video or image folder path");
  ExpectRefused(video + R"({"flights": ["cam1.avi"]})",
                "calibration.flights: expected {\"<camera id>\": path, ...}");
  ExpectRefused(video + R"({"target_correspondences": 5})",
                "calibration.target_correspondences: must be in [30, 1000000]");
  ExpectRefused(video + R"({"flight": {}})", "calibration.flight: unknown key");
  ExpectRefused(video + "[]", "calibration: expected an object, found array");
  ExpectRefused(R"("source": {"type": "demo"}, "calibration": {})",
                "calibration: the demo source flies the simulated calibration flight: give none");
}

}  // namespace
}  // namespace skywatch::server::testing
