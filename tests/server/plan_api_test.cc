// POST /api/v1/plan (issue 26): the plan of the layout in the body, the same
// numbers as the engine's own plan, and bad bodies as 400 naming the problem.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "engine/sim/presets.h"
#include "server/http/plan_json.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server {
namespace {

using boost::beast::http::verb;
using nlohmann::json;
using testing::HttpClient;
using testing::TestServer;

TEST(PlanApi, AnswersThePlanOfTheRigInTheBody) {
  TestServer s;
  HttpClient client(s.port());
  const Rig rig = sim::PresetScenario("demo").rig;
  json body = {{"rig", json::parse(RigToJson(rig))},
               {"options", {{"altitudes_m", {20, 50}}, {"grid", 12}, {"suggest", true}}}};
  const auto r = client.Request(verb::post, "/api/v1/plan", s.viewer, body.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  PlanRequest request;
  request.plan.altitudes_m = {20, 50};
  request.plan.grid = 12;
  const json expected = PlanToJson(rig, PlanRig(rig, request));
  EXPECT_EQ(r.Json(), expected);
  EXPECT_LT(r.Json()["suggestion"]["median_bound_rms_m_after"].get<double>(),
            r.Json()["suggestion"]["median_bound_rms_m_before"].get<double>());
  // R_wc is row-major as in the rig file: its third column, the optical axis,
  // is tilted by tilt_deg towards tilt_azimuth_deg (clockwise from north).
  const json suggestion = r.Json()["suggestion"];
  const auto R = suggestion["R_wc"].get<std::vector<double>>();
  const double tilt = suggestion["tilt_deg"].get<double>() * M_PI / 180;
  const double azimuth = suggestion["tilt_azimuth_deg"].get<double>() * M_PI / 180;
  ASSERT_GT(tilt, 0);
  EXPECT_NEAR(R[2], std::sin(tilt) * std::sin(azimuth), 1e-12);
  EXPECT_NEAR(R[5], std::sin(tilt) * std::cos(azimuth), 1e-12);
  EXPECT_NEAR(R[8], std::cos(tilt), 1e-12);

  // The grid over a square of our choosing: the same cells for two layouts.
  body["options"] = {
      {"altitudes_m", {20}}, {"grid", 10}, {"extent_m", 100}, {"centre_m", {30, -20}}};
  const auto centred = client.Request(verb::post, "/api/v1/plan", s.viewer, body.dump());
  ASSERT_EQ(centred.status, 200) << centred.body;
  EXPECT_DOUBLE_EQ(centred.Json()["grid"]["x_min"].get<double>(), 30 - 50);
  EXPECT_DOUBLE_EQ(centred.Json()["grid"]["y_min"].get<double>(), -20 - 50);
  request.plan.altitudes_m = {20};
  request.plan.grid = 10;
  request.plan.extent_m = 100;
  request.plan.centre_m = Eigen::Vector2d(30, -20);
  request.suggest = false;
  EXPECT_EQ(centred.Json(), PlanToJson(rig, PlanRig(rig, request)));

  const auto refuse = [&](const json& bad, const std::string& named) {
    const auto answer = client.Request(verb::post, "/api/v1/plan", s.viewer, bad.dump());
    EXPECT_EQ(answer.status, 400) << named;
    EXPECT_NE(answer.body.find(named), std::string::npos) << answer.body;
  };
  refuse({{"rig", body["rig"]}, {"options", {{"grid", 0}}}}, "grid");
  refuse({{"rig", body["rig"]}, {"options", {{"grid", 500}}}}, "grid");
  refuse({{"rig", body["rig"]}, {"options", {{"altitude", 20}}}}, "altitude");
  refuse({{"options", {{"grid", 5}}}}, "rig");
  refuse({{"rig", body["rig"]}, {"options", {{"centre_m", {1}}}}}, "centre_m");
  json unposed = body["rig"];
  unposed["cameras"][2].erase("pose");
  refuse({{"rig", unposed}}, "cam3");
}

}  // namespace
}  // namespace skywatch::server
