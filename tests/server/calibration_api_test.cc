// The calibration wizard's routes over a real socket, on the demo site's
// simulated calibration flight (calibration-flight preset shortened to 2 fps
// x 30 s, rendered in process): every step, the bad-input errors, progress on
// the WebSocket, the saved layout against the simulator's truth, layout
// restore, and resuming from the persisted state.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "engine/io/rig_io.h"
#include "server/app/demo_calibration.h"
#include "server/http/http_server.h"
#include "server/wizard/calibration_api.h"
#include "server/wizard/calibration_boards.h"
#include "server/wizard/calibration_session.h"
#include "tests/server/layout_truth.h"
#include "tests/server/openapi_spec.h"
#include "tests/server/server_fixture.h"
#include "tests/server/test_client.h"

namespace skywatch::server {
namespace {

using nlohmann::json;
using testing::HttpClient;
using testing::HttpResult;
using testing::WaitFor;
using testing::WsClient;

// A server with the wizard mounted on `site`, its state persisted in `state_path`.
struct WizardServer {
  WizardServer(CalibrationSite site, const std::string& state_path) {
    db::SqliteStoreOptions store_options;
    store_options.path = ":memory:";
    store_options.flush_interval_s = 0.05;
    store = db::OpenSqliteStore(store_options);
    CalibrationSessionOptions options;
    options.state_path = state_path;
    session = std::make_unique<CalibrationSession>(std::move(site), bus, options);
    ServerOptions server_options;
    server_options.address = "127.0.0.1";
    server_options.port = 0;
    calibration = std::make_unique<CalibrationApi>(*store);
    calibration->SetSession(session.get());
    server_options.api.routes = calibration->Routes();
    server = std::make_unique<Server>(server_options, *store, bus, std::nullopt);
    server->Start();
    viewer = server->auth().CreateToken(Role::kViewer, "viewer", 1.0).first;
    op = server->auth().CreateToken(Role::kOperator, "operator", 1.0).first;
    client = std::make_unique<HttpClient>(server->port());
  }
  ~WizardServer() {
    client.reset();
    server.reset();
    calibration.reset();
    session.reset();
    store.reset();
  }
  // Every answer is checked against docs/openapi.yaml (status documented,
  // JSON body fits the schema); the operations called are collected.
  HttpResult Call(http::verb method, const std::string& path, const json& body = nullptr,
                  const std::string& token = "") {
    HttpResult r = client->Request(method, "/api/v1/calibration" + path, token.empty() ? op : token,
                                   body.is_null() ? "" : body.dump());
    std::string verb(http::to_string(method));
    for (auto& c : verb) c = static_cast<char>(std::tolower(c));
    const std::string doc_path = testing::DocPath(spec, "/calibration" + path);
    const auto errors =
        testing::CheckResponse(spec, validator, verb, doc_path, r.status, r.content_type, r.body);
    EXPECT_TRUE(errors.empty()) << verb << " " << path << ": " << ::testing::PrintToString(errors)
                                << " " << r.body.substr(0, 300);
    called.insert(verb + " " + doc_path);
    return r;
  }
  std::string Error(const HttpResult& r) { return r.Json().value("error", std::string()); }

  std::unique_ptr<db::Store> store;
  events::EventBus bus;
  std::unique_ptr<CalibrationSession> session;
  std::unique_ptr<CalibrationApi> calibration;
  std::unique_ptr<Server> server;
  std::unique_ptr<HttpClient> client;
  std::string viewer, op;
  const json spec = testing::LoadOpenApi(SKYWATCH_OPENAPI);
  const testing::Validator validator{spec};
  std::set<std::string> called;  // "get /calibration/layouts/{id}"
};

const json kCameras = {{"cameras", {"cam1", "cam2", "cam3", "cam4"}}};
// The preset's mounts are 12 m apart; measured with 1 cm errors.
const json kBaselines = {{"baselines",
                          {{{"a", "cam1"}, {"b", "cam2"}, {"distance_m", 12.01}},
                           {{"a", "cam1"}, {"b", "cam3"}, {"distance_m", 11.99}}}}};

// Worst pixel distance between two cameras' projections of rays up to
// `max_deg` off the axis (their parameters trade off against each other).
double ProjectionDifferencePx(const Camera& a, const Camera& b, double max_deg) {
  double worst = 0;
  for (double deg = 0; deg <= max_deg; deg += 2.5) {
    for (double az = 0; az < 360; az += 45) {
      const double th = deg * M_PI / 180, ph = az * M_PI / 180;
      const Eigen::Vector3d ray(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                                std::cos(th));
      const auto pa = a.ImgFromCam(ray);
      const auto pb = b.ImgFromCam(ray);
      if (!pa || !pb) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, (*pa - *pb).norm());
    }
  }
  return worst;
}

std::string Jpeg(const cv::Mat& image) {
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes);
  return EncodeBase64(std::string(bytes.begin(), bytes.end()));
}

TEST(CalibrationApi, WizardWalkRecoversTheSimulatedRigAndResumes) {
  const auto dir = testing::FreshDir("calibration_wizard");
  const std::string state = (dir / "wizard.json").string();
  WizardServer s(DemoCalibrationSite(), state);
  using http::verb;

  // Step 1: cameras.
  auto r = s.Call(verb::get, "", nullptr, s.viewer);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["step"], "cameras");
  EXPECT_EQ(r.Json()["site_cameras"].size(), 4u);
  EXPECT_TRUE(r.Json()["demo_chessboards"].get<bool>());

  // Step 1, cam1's intrinsics from the demo's chessboard images, uploaded
  // one by one, with the bad uploads refused or listed.
  const Rig truth = DemoFlightScenario().rig;
  const auto board_start = std::chrono::steady_clock::now();
  r = s.Call(verb::get, "/chessboard/cam1/demo", nullptr, s.viewer);
  ASSERT_EQ(r.status, 200);
  const json demo = r.Json();
  ASSERT_EQ(demo["images"].size(), 10u);
  const auto upload = [&](const std::string& cam, const std::string& name,
                          const std::string& data) {
    return s.Call(verb::post, "/chessboard/" + cam + "/images",
                  {{"name", name}, {"board", demo["board"]}, {"data", data}});
  };
  r = upload("cam1", "notes.txt", EncodeBase64("not an image"));
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "'notes.txt' is not an image (PNG, JPEG, BMP or TIFF expected)");
  r = upload("cam1", "small.jpg", Jpeg(cv::Mat(480, 640, CV_8U, cv::Scalar(90))));
  EXPECT_EQ(s.Error(r), "'small.jpg' is 640 x 480, the camera's images are 1024 x 1024");
  EXPECT_EQ(s.Error(upload("cam1", "x.jpg", "%%%")), "data: not base64");
  EXPECT_EQ(s.Error(upload("cam9", "x.jpg", Jpeg(cv::Mat(8, 8, CV_8U)))), "unknown camera 'cam9'");
  r = upload("cam1", "blank.jpg", Jpeg(cv::Mat(1024, 1024, CV_8U, cv::Scalar(40))));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["images"][0]["failure"], "board not found");
  for (int i = 0; i < 2; ++i) {
    const json& im = demo["images"][i];
    r = upload("cam1", im["name"], im["data"]);
    ASSERT_EQ(r.status, 200) << r.body;
  }
  EXPECT_EQ(r.Json()["found"], 2);
  EXPECT_EQ(r.Json()["images"].size(), 3u);
  r = s.Call(verb::post, "/chessboard/cam1/calibrate");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "cam1: the board was found in 2 of 3 images, at least 3 are needed");
  for (std::size_t i = 2; i < demo["images"].size(); ++i) {
    const json& im = demo["images"][i];
    ASSERT_EQ(upload("cam1", im["name"], im["data"]).status, 200);
  }
  r = s.Call(verb::post, "/chessboard/cam1/calibrate");
  ASSERT_EQ(r.status, 200) << r.body;
  const json board_fit = r.Json();
  EXPECT_EQ(board_fit["found"], 10) << board_fit.dump();
  const double board_rms = board_fit["rms_px"].get<double>();
  EXPECT_LT(board_rms, 0.15);
  const Camera& true_cam1 = truth.cameras[0].camera;
  const Camera fitted_cam1(true_cam1.model(), 1024, 1024,
                           board_fit["params"].get<std::vector<double>>(), true_cam1.fov_deg());
  const double board_px = ProjectionDifferencePx(fitted_cam1, true_cam1, 70);
  EXPECT_LT(board_px, 0.5);
  std::printf(
      "cam1 from %d demo chessboard images: RMS %.3f px, projection vs truth <= %.3f px "
      "within 70 deg (render, uploads and fit %.1f s)\n",
      board_fit["found"].get<int>(), board_rms, board_px,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - board_start).count());
  r = s.Call(verb::put, "/cameras",
             {{"cameras", {"cam1", "cam2"}}, {"intrinsics_from", {{"cam2", "chessboard"}}}});
  EXPECT_EQ(s.Error(r),
            "intrinsics_from.cam2: no chessboard calibration yet: upload images and calibrate");
  EXPECT_EQ(s.Call(verb::put, "/cameras", kCameras, s.viewer).status, 403);
  r = s.Call(verb::put, "/cameras", {{"cameras", {"cam1", "cam7"}}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "cameras: unknown camera 'cam7'");
  EXPECT_EQ(s.Error(s.Call(verb::put, "/cameras", {{"cameras", {"cam1"}}})),
            "cameras: choose at least two cameras");
  json cameras = kCameras;
  cameras["intrinsics_from"] = {{"cam1", "chessboard"}, {"cam2", "stored"}};
  r = s.Call(verb::put, "/cameras", cameras);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.Json()["step"], "baselines");
  EXPECT_EQ(r.Json()["site_cameras"][0]["intrinsics_from"], "chessboard");
  EXPECT_EQ(r.Json()["site_cameras"][0]["chessboard"]["rms_px"], board_rms);
  EXPECT_EQ(r.Json()["site_cameras"][1]["intrinsics_from"], "stored");

  // Step 2: baselines; the solve refuses to run without one.
  r = s.Call(verb::put, "/baselines", {{"baselines", json::array()}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "baselines: enter at least one measured distance between camera centres");
  r = s.Call(verb::post, "/solve");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r),
            "no measured baseline: enter at least one distance between camera centres (step 2)");
  r = s.Call(verb::put, "/baselines",
             {{"baselines", {{{"a", "cam1"}, {"b", "cam2"}, {"distance_m", -3}}}}});
  EXPECT_EQ(s.Error(r), "baselines[0]: distance_m must be a positive number of metres");
  r = s.Call(verb::put, "/baselines", {{"baselines", {{{"a", "cam1"}, {"b", "cam2"}}}}});
  EXPECT_EQ(s.Error(r), "baselines[0].distance_m: expected the measured distance in metres");
  ASSERT_EQ(s.Call(verb::put, "/baselines", kBaselines).status, 200);
  r = s.Call(verb::post, "/solve");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "no spots yet: fly the lamp first (step 3)");
  EXPECT_EQ(s.Call(verb::get, "/review", nullptr, s.viewer).status, 409);

  // Step 3: the lamp flight, progress on the WebSocket.
  WsClient ws(s.server->port(), "/api/v1/stream", s.viewer);
  r = s.Call(verb::post, "/flight");
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(s.Call(verb::post, "/flight").status, 409);
  const auto progress = ws.ReadType("calibration", std::chrono::seconds(30));
  ASSERT_TRUE(progress);
  EXPECT_EQ((*progress)["stage"], "spots");
  ASSERT_TRUE(WaitFor([&] { return s.Call(verb::get, "/flight").Json()["status"] != "running"; },
                      std::chrono::seconds(120)));
  const json flight = s.Call(verb::get, "/flight", nullptr, s.viewer).Json();
  ASSERT_EQ(flight["status"], "done") << flight.dump();
  EXPECT_EQ(flight["progress"], 1.0);
  const json& coverage = flight["coverage"];
  // 60 frame sets flown: the lamp is seen by two or more cameras in nearly all.
  EXPECT_GE(coverage["correspondences"].get<int>(), 50);
  EXPECT_TRUE(coverage["enough"].get<bool>());
  EXPECT_EQ(coverage["guidance"].back(),
            "enough spots: " + std::to_string(coverage["correspondences"].get<int>()) + " / 40");
  for (const auto& c : flight["cameras"]) {
    EXPECT_EQ(c["frames"], 60) << c.dump();
    EXPECT_GE(c["spots"].get<int>(), 30) << c.dump();
  }
  for (const auto& c : coverage["cameras"]) {
    // The lawn-mower patch covers part of each image: guidance names the rest.
    EXPECT_GT(c["fraction"].get<double>(), 0.05);
    EXPECT_LT(c["fraction"].get<double>(), 0.9);
    EXPECT_FALSE(c["empty_regions"].empty());
  }

  // The flight's newest frame per camera, for the live view.
  r = s.Call(verb::get, "/flight/images", nullptr, s.viewer);
  ASSERT_EQ(r.status, 200);
  const json images = r.Json();  // named: a range-for over a temporary's member dangles
  ASSERT_EQ(images.at("cameras").size(), 4u);
  for (const auto& im : images.at("cameras")) {
    const std::string bytes = DecodeBase64(im["data"].get<std::string>());
    const cv::Mat jpeg =
        cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(jpeg.cols, 256);
    EXPECT_EQ(im["width"], 256);
    EXPECT_EQ(im["source_width"], 1024);
    EXPECT_GE(im["frame"].get<int>(), 0);
  }

  // Step 4: solve, progress as `calibration` messages up to "done".
  r = s.Call(verb::post, "/solve");
  ASSERT_EQ(r.status, 202) << r.body;
  bool done = false;
  for (int i = 0; i < 200 && !done; ++i) {
    const auto m = ws.ReadType("calibration", std::chrono::seconds(60));
    ASSERT_TRUE(m);
    done = (*m)["stage"] == "done" && (*m)["progress"] == 1.0;
  }
  EXPECT_TRUE(done);
  s.session->WaitIdle();

  // Step 5: review.
  r = s.Call(verb::get, "/review", nullptr, s.viewer);
  ASSERT_EQ(r.status, 200) << r.body;
  const json review = r.Json();
  ASSERT_EQ(review["cameras"].size(), 4u);
  for (const auto& c : review["cameras"]) {
    EXPECT_TRUE(c["calibrated"].get<bool>()) << c["status"];
    EXPECT_LT(c["reprojection_rms_px"].get<double>(), 0.1);
    int counted = 0;
    for (int n : c["histogram"]) counted += n;
    EXPECT_GE(counted, c["inliers"].get<int>());
    EXPECT_FALSE(c["residuals"].empty());
  }
  // The histogram's bins scale with the RMS: 20 bins over 4-10 x the worst.
  double worst_rms = 0;
  for (const auto& c : review["cameras"])
    worst_rms = std::max(worst_rms, c["reprojection_rms_px"].get<double>());
  const double range = 20 * review["histogram_bin_px"].get<double>();
  EXPECT_GE(range, 4 * worst_rms);
  EXPECT_LE(range, 10 * worst_rms);
  std::printf("review: worst camera RMS %.4f px, histogram 20 bins of %.4f px\n", worst_rms,
              range / 20);
  EXPECT_GE(review["points"].size(), 50u);
  for (const auto& b : review["baselines"])
    EXPECT_LT(std::abs(b["error_m"].get<double>()), 0.02) << b.dump();
  EXPECT_EQ(s.Call(verb::get, "", nullptr, s.viewer).Json()["step"], "review");

  // Step 6: save; the active layout is the simulator's truth (camera 1's frame).
  // The operator gives the site's WGS84 origin with it (spec
  // "Geo-referencing"), checked as the rig reader checks a rig's `site`.
  const auto before = s.store->RigVersions();
  const std::vector<std::pair<json, std::string>> bad_sites = {
      {{{"site", {{"lat_deg", 95}, {"lon_deg", -1.8}, {"alt_m", 100}}}},
       "site.lat_deg: out of range"},
      {{{"site", {{"lat_deg", 51.2}, {"lon_deg", 181}, {"alt_m", 100}}}},
       "site.lon_deg: out of range"},
      {{{"site", {{"lat_deg", 51.2}, {"lon_deg", -1.8}}}}, "site: missing required key 'alt_m'"},
      {{{"site", {{"lat_deg", "51"}, {"lon_deg", -1.8}, {"alt_m", 100}}}}, "site.lat_deg"},
      {{{"site", {{"name", "north field"}}}}, "site: expected {lat_deg, lon_deg, alt_m}"},
      {{{"origin", 1}}, "unknown key 'origin'"}};
  for (const auto& [body, what] : bad_sites) {
    r = s.Call(verb::post, "/save", body);
    EXPECT_EQ(r.status, 400) << body.dump();
    EXPECT_NE(r.body.find(what), std::string::npos) << body.dump() << ": " << r.body;
  }
  EXPECT_EQ(s.store->RigVersions().size(), before.size()) << "a refused save stores nothing";
  r = s.Call(verb::post, "/save",
             {{"site", {{"lat_deg", 51.1789}, {"lon_deg", -1.8262}, {"alt_m", 100.5}}}});
  ASSERT_EQ(r.status, 200) << r.body;
  const std::int64_t version = r.Json()["version"];
  const auto rig_text = s.client->Request(verb::get, "/api/v1/rig", s.viewer);
  ASSERT_EQ(rig_text.status, 200);
  const Rig rig = ParseRig(rig_text.body, "GET /rig");
  ASSERT_EQ(rig.cameras.size(), 4u);
  ASSERT_TRUE(rig.site.has_value());
  EXPECT_EQ(rig.site->lat_deg, 51.1789);
  EXPECT_EQ(rig.site->lon_deg, -1.8262);
  EXPECT_EQ(rig.site->alt_m, 100.5);
  // The review's rig (the console's coverage of the solved layout) is what
  // save made active, with the origin.
  json saved = json::parse(rig_text.body);
  saved.erase("site");
  EXPECT_EQ(review["rig"], saved);
  // The solve used cam1's chessboard intrinsics, the others' stored ones.
  EXPECT_EQ(rig.cameras[0].camera.params(), fitted_cam1.params());
  EXPECT_EQ(rig.cameras[1].camera.params(), truth.cameras[1].camera.params());
  const auto error = testing::LayoutErrorAgainstTruth(rig, truth, 12.0);
  EXPECT_LT(error.max_rotation_deg, 0.05);
  EXPECT_LT(error.max_centre_fraction, 0.005);
  std::printf(
      "wizard on the simulated flight: max rotation error %.4f deg, max centre error %.3f %%\n",
      error.max_rotation_deg, 100 * error.max_centre_fraction);
  EXPECT_EQ(s.Call(verb::get, "", nullptr, s.viewer).Json()["saved_version"], version);

  // Layouts: listed, viewed, an earlier one restored as a new active version.
  r = s.Call(verb::get, "/layouts", nullptr, s.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.Json().size(), before.size() + 1);
  EXPECT_EQ(s.Call(verb::get, "/layouts/999", nullptr, s.viewer).status, 404);
  EXPECT_EQ(s.Call(verb::get, "/layouts/x1", nullptr, s.viewer).status, 400);
  r = s.Call(verb::get, "/layouts/" + std::to_string(version), nullptr, s.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.Json()["rig"]["cameras"].size(), 4u);
  EXPECT_EQ(
      s.Call(verb::post, "/layouts/" + std::to_string(version) + "/restore", nullptr, s.viewer)
          .status,
      403);
  r = s.Call(verb::post, "/layouts/" + std::to_string(version) + "/restore");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto active = s.store->ActiveRig();
  ASSERT_TRUE(active);
  EXPECT_EQ(active->id, r.Json()["version"].get<std::int64_t>());
  EXPECT_EQ(active->json, rig_text.body);

  // Leaving and coming back: a new session on the same state file resumes.
  events::EventBus bus;
  CalibrationSessionOptions options;
  options.state_path = state;
  CalibrationSession resumed(DemoCalibrationSite(), bus, options);
  const json again = resumed.State();
  EXPECT_EQ(again["step"], "saved");
  EXPECT_EQ(again["site_cameras"][0]["intrinsics_from"], "chessboard");
  EXPECT_EQ(again["site_cameras"][0]["chessboard"], board_fit);
  EXPECT_EQ(again["baselines"].size(), 2u);
  EXPECT_EQ(again["flight"]["spots"], flight["spots"]);
  EXPECT_EQ(resumed.Review(), review);
  EXPECT_EQ(json::parse(resumed.RigToSave()), saved) << "the same layout, but for its origin";

  // The walk called every documented /calibration operation (each answer
  // was checked against docs/openapi.yaml in Call).
  s.Call(verb::delete_, "/chessboard/cam2");
  s.Call(verb::delete_, "/flight");  // 409: none running
  r = s.Call(verb::post, "/reset");
  EXPECT_EQ(r.Json()["step"], "cameras");
  testing::ForEachOperation(
      s.spec, "/calibration", [&](const std::string& path, const std::string& method, const json&) {
        EXPECT_TRUE(s.called.count(method + " " + path)) << method << " " << path;
      });
}

// A flight in which one camera never sees the lamp, and one too short.
TEST(CalibrationApi, SolveRefusesACameraWithoutSpotsAndTooFewSpots) {
  DemoFlightOptions short_flight;
  short_flight.duration_s = 5;  // 10 frame sets
  CalibrationSite site = DemoCalibrationSite(short_flight);
  const auto demo_open = site.open_flight;
  site.open_flight = [demo_open](const std::vector<CameraId>& ids) {
    auto sources = demo_open(ids);
    // cam4 is capped: black frames in its place.
    for (auto& src : sources) {
      if (src.camera != "cam4") continue;
      auto frames = std::make_shared<int>(0);
      src.source = std::make_unique<CallbackSource>([frames](std::chrono::milliseconds) {
        if ((*frames)++ >= 10) return GrabResult::End();
        Frame f;
        f.frame_id = *frames - 1;
        f.image = cv::Mat(1024, 1024, CV_8U, cv::Scalar(0));
        return GrabResult::Of(std::move(f));
      });
    }
    return sources;
  };
  WizardServer s(std::move(site), "");
  using http::verb;
  // Invalid UTF-8 in a body is a 400 naming it (it once took serve down).
  const auto bad = s.client->Request(verb::put, "/api/v1/calibration/cameras", s.op,
                                     "{\"cameras\": [\"cam\xff\"]}");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(s.Error(bad), "request body: not valid UTF-8 (byte 17)");
  ASSERT_EQ(s.Call(verb::put, "/cameras", kCameras).status, 200);
  ASSERT_EQ(s.Call(verb::put, "/baselines", kBaselines).status, 200);
  ASSERT_EQ(s.Call(verb::post, "/flight").status, 202);
  s.session->WaitIdle();
  const json flight = s.Call(verb::get, "/flight").Json();
  ASSERT_EQ(flight["status"], "done");
  EXPECT_EQ(flight["cameras"][3]["spots"], 0);
  const json& guidance = flight["coverage"]["guidance"];
  EXPECT_NE(std::find(guidance.begin(), guidance.end(),
                      "cam4 has no spots: fly the lamp where it can see it"),
            guidance.end())
      << guidance.dump();
  auto r = s.Call(verb::post, "/solve");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r), "cam4 has no spots: fly the lamp through its view (step 3)");
  // Without cam4: 10 frame sets are too few.
  ASSERT_EQ(s.Call(verb::put, "/cameras", {{"cameras", {"cam1", "cam2", "cam3"}}}).status, 200);
  ASSERT_EQ(s.Call(verb::put, "/baselines", kBaselines).status, 200);
  ASSERT_EQ(s.Call(verb::post, "/flight").status, 202);
  s.session->WaitIdle();
  r = s.Call(verb::post, "/solve");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(s.Error(r),
            "too few spots: 10 frames seen by two or more cameras, at least 30 are "
            "needed (step 3)");
  EXPECT_EQ(s.Call(verb::post, "/save").status, 409);
  EXPECT_EQ(s.Call(verb::delete_, "/flight").status, 409);  // none running
}

}  // namespace
}  // namespace skywatch::server
