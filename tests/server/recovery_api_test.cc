// The recovery console's API over real sockets (docs/server.md "Recovery"):
// roles (viewer reads, operator/admin command, 401 without a token), bad
// input, the audit log, and the demo site's cooperative drone recovered end
// to end: the demo engine's simulated cameras see the vehicle simulator, the
// real pipeline tracks it, the controller lands it on the pad, the
// `recovery` stream messages show the phases.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/guidance/recovery_controller.h"
#include "server/app/demo_engine.h"
#include "server/app/demo_recovery.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using http::verb;
using nlohmann::json;

constexpr double kSpeed = 4.0;  // the demo site runs 4x real time

// The demo site's simulated cameras (observation mode), kSpeed x real time.
DemoEngineOptions Options() {
  DemoEngineOptions o;
  o.cameras = DemoCameras::kSimulated;
  o.speed = kSpeed;
  return o;
}

// A TestServer with the demo engine on its bus and its controller handed to
// the API, as `skywatch serve` wires them.
struct DemoSite {
  DemoSite() : engine(StartDemoEngine(s.bus, Options())) {
    s.server->api().recovery().SetController(engine->recovery());
  }
  ~DemoSite() {
    s.server->api().recovery().SetController(nullptr);
    engine.reset();
  }
  // The confirmed track nearest the drone's loiter circle (5 m above the
  // pad, seen by the array), once there is one within 3 m of it.
  std::optional<std::int64_t> DroneTrack(HttpClient& client) {
    const Eigen::Vector3d centre = DemoPad() + Eigen::Vector3d(3.0, 2.0, 5.0);
    std::optional<std::int64_t> id;
    WaitFor(
        [&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          for (const auto& t : client.Get("/api/v1/tracks", s.viewer).Json()) {
            const auto& p = t["position"];
            const Eigen::Vector3d pos(p[0], p[1], p[2]);
            if ((pos - centre).norm() < 3.0) id = t["id"].get<std::int64_t>();
          }
          return id.has_value();
        },
        std::chrono::milliseconds(10000));
    return id;
  }
  TestServer s;
  std::unique_ptr<RunningEngine> engine;
};

TEST(RecoveryApi, WithoutAVehicleGetSaysUnavailableAndCommandsAre503) {
  TestServer s;
  HttpClient client(s.port());
  const auto get = client.Get("/api/v1/recovery", s.viewer);
  ASSERT_EQ(get.status, 200);
  EXPECT_EQ(get.Json()["available"], false);
  EXPECT_EQ(get.Json()["phase"], "idle");
  const auto arm = client.Request(verb::post, "/api/v1/recovery/arm", s.op, R"({"track_id": 1})");
  EXPECT_EQ(arm.status, 503);
  EXPECT_EQ(arm.Json()["error"], "no recoverable vehicle on this site");
  EXPECT_EQ(client.Request(verb::post, "/api/v1/recovery/start", s.op).status, 503);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/recovery/abort", s.admin).status, 503);
}

TEST(RecoveryApi, RolesBadInputAndTheAuditLog) {
  DemoSite site;
  TestServer& s = site.s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/recovery").status, 401);
  const auto get = client.Get("/api/v1/recovery", s.viewer);
  ASSERT_EQ(get.status, 200);
  EXPECT_EQ(get.Json()["available"], true);
  EXPECT_EQ(get.Json()["vehicle"], "simulated");
  EXPECT_EQ(get.Json()["may_command"], false);  // a viewer
  EXPECT_EQ(client.Get("/api/v1/recovery", s.op).Json()["may_command"], true);
  EXPECT_EQ(get.Json()["armed"], false);
  EXPECT_FALSE(get.Json().contains("track_id"));
  const Eigen::Vector3d pad = DemoPad();
  EXPECT_EQ(get.Json()["pad"], json::array({pad.x(), pad.y(), pad.z()}));

  // Commands: 401 without a token, 403 for a viewer, whatever the body.
  for (const std::string route : {"arm", "start", "abort"}) {
    const std::string target = "/api/v1/recovery/" + route;
    EXPECT_EQ(client.Request(verb::post, target, "", R"({"track_id": 1})").status, 401) << route;
    const auto denied = client.Request(verb::post, target, s.viewer, R"({"track_id": 1})");
    EXPECT_EQ(denied.status, 403) << route;
    EXPECT_NE(denied.Json()["error"].get<std::string>().find("needs operator"), std::string::npos);
  }
  EXPECT_EQ(client.Request(verb::get, "/api/v1/recovery/arm", s.op).status, 405);
  // Bad bodies are 400 naming the problem.
  for (const std::string body :
       {"", "{", "[]", R"({"track_id": "7"})", R"({"track_id": 0})", R"({"track_id": 1.5})",
        R"({"track": 7})", R"({"track_id": 7, "force": true})", "{\"track_id\": \"\xff\"}"}) {
    const auto bad = client.Request(verb::post, "/api/v1/recovery/arm", s.op, body);
    EXPECT_EQ(bad.status, 400) << body;
    EXPECT_EQ(bad.Json()["error"].get<std::string>().rfind("request body", 0), 0u) << body;
  }
  const auto missing =
      client.Request(verb::post, "/api/v1/recovery/arm", s.op, R"({"track_id": 999999})");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.Json()["error"], "no live track 999999");
  const auto not_armed = client.Request(verb::post, "/api/v1/recovery/start", s.op);
  EXPECT_EQ(not_armed.status, 409);
  EXPECT_EQ(not_armed.Json()["error"], "not armed: arm a track first");

  // An operator arms the drone's track, an admin disarms it.
  const auto track = site.DroneTrack(client);
  ASSERT_TRUE(track) << "no track near the drone's loiter circle";
  const auto armed =
      client.Request(verb::post, "/api/v1/recovery/arm", s.op, json{{"track_id", *track}}.dump());
  ASSERT_EQ(armed.status, 200) << armed.body;
  EXPECT_EQ(armed.Json()["armed"], true);
  EXPECT_EQ(armed.Json()["track_id"], *track);
  EXPECT_EQ(armed.Json()["phase"], "idle");
  EXPECT_LT(std::abs(armed.Json()["distance_vertical_m"].get<double>() - 5.0), 1.0);
  const auto disarmed = client.Request(verb::post, "/api/v1/recovery/abort", s.admin);
  ASSERT_EQ(disarmed.status, 200);
  EXPECT_EQ(disarmed.Json()["armed"], false);
  EXPECT_EQ(disarmed.Json()["reason"], "disarmed by the operator");

  const auto audit = client.Get("/api/v1/audit", s.admin).Json();
  std::vector<std::string> actions;
  for (const auto& e : audit) {
    const std::string action = e["action"];
    if (action.rfind("recovery.", 0) == 0)
      actions.push_back(action + " " + e["detail"].get<std::string>());
  }
  // Newest first: the admin's abort, the operator's arm, the refused ones.
  ASSERT_GE(actions.size(), 4u);
  EXPECT_EQ(actions[0], "recovery.abort track " + std::to_string(*track) + " in phase idle");
  EXPECT_EQ(actions[1], "recovery.arm track " + std::to_string(*track));
  EXPECT_EQ(actions[2], "recovery.start track 0 refused: not armed: arm a track first");
  EXPECT_EQ(actions[3], "recovery.arm track 999999 refused: no live track 999999");
}

TEST(RecoveryApi, TheDemoDroneLandsOnThePadPhasesStreamed) {
  DemoSite site;
  TestServer& s = site.s;
  HttpClient client(s.port());
  const auto track = site.DroneTrack(client);
  ASSERT_TRUE(track) << "no track near the drone's loiter circle";
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  ASSERT_EQ(
      client.Request(verb::post, "/api/v1/recovery/arm", s.op, json{{"track_id", *track}}.dump())
          .status,
      200);
  const auto started = client.Request(verb::post, "/api/v1/recovery/start", s.admin);
  ASSERT_EQ(started.status, 200) << started.body;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> phases;
  json last;
  double max_command = 0;
  // Bounded: 100 s of site time.
  while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(100 / kSpeed)) {
    const auto m = ws.ReadType("recovery", std::chrono::milliseconds(2000));
    ASSERT_TRUE(m) << "no recovery message";
    if (!(*m)["armed"].get<bool>()) continue;
    last = *m;
    const std::string phase = (*m)["phase"];
    if (phases.empty() || phases.back() != phase) phases.push_back(phase);
    const auto& v = (*m)["command"]["velocity"];
    max_command = std::max(max_command,
                           std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
    if (phase == "landed" || phase == "abort") break;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // idle: the start's own status (the phase moves at the next frame set).
  const std::vector<std::string> expected = {"idle",    "align", "approach",
                                             "descend", "land",  "landed"};
  // A short hold (a missed frame under load) may appear; never an abort.
  std::vector<std::string> without_holds;
  for (const auto& p : phases)
    if (p != "hold" && (without_holds.empty() || without_holds.back() != p))
      without_holds.push_back(p);
  EXPECT_EQ(without_holds, expected) << last.dump();
  ASSERT_EQ(last["phase"], "landed") << last.dump();
  EXPECT_EQ(last["command"]["land_sent"], true);
  EXPECT_LE(max_command, 1.5 + 1e-9);
  // Where the vehicle reports it touched down (the simulator's truth).
  const auto& p = last["vehicle_position"];
  ASSERT_TRUE(p.is_array()) << last.dump();
  const double error =
      std::hypot(p[0].get<double>() - DemoPad().x(), p[1].get<double>() - DemoPad().y());
  std::cout << "demo drone landed " << error << " m from the pad centre, " << wall_s * kSpeed
            << " s of site time after start (" << wall_s << " s wall)\n";
  EXPECT_LT(error, 0.5);  // on the 1 m pad
  EXPECT_LT(p[2].get<double>(), 0.01);
  // GET agrees with the stream.
  EXPECT_EQ(client.Get("/api/v1/recovery", s.viewer).Json()["phase"], "landed");
}

}  // namespace
}  // namespace skywatch::server::testing
