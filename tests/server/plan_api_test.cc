// POST /api/v1/plan (issue 26): the plan of the layout in the body, the same
// numbers as the engine's own plan, and bad bodies as 400 naming the problem.
#include <gtest/gtest.h>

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

  const auto refuse = [&](const json& bad, const std::string& named) {
    const auto answer = client.Request(verb::post, "/api/v1/plan", s.viewer, bad.dump());
    EXPECT_EQ(answer.status, 400) << named;
    EXPECT_NE(answer.body.find(named), std::string::npos) << answer.body;
  };
  refuse({{"rig", body["rig"]}, {"options", {{"grid", 0}}}}, "grid");
  refuse({{"rig", body["rig"]}, {"options", {{"grid", 500}}}}, "grid");
  refuse({{"rig", body["rig"]}, {"options", {{"altitude", 20}}}}, "altitude");
  refuse({{"options", {{"grid", 5}}}}, "rig");
  json unposed = body["rig"];
  unposed["cameras"][2].erase("pose");
  refuse({{"rig", unposed}}, "cam3");
}

}  // namespace
}  // namespace skywatch::server
