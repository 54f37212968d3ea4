// Zones through the API and alerts end to end in one process: a real server
// on 127.0.0.1, the engine's AlertMonitor on the bus (as `serve` wires it),
// track updates crossing a zone -> stored alerts, `alert` stream messages,
// acknowledgement; zone edits reach the rules and the stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "engine/alerts/alert_monitor.h"
#include "server/http/zone_json.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using http::verb;
using nlohmann::json;

const char* kTower =
    R"({"id": "tower", "type": "cylinder", "center": [0, 0], "radius": 10, "z_min": 20,
        "z_max": 60})";

// A TestServer whose bus also carries the alert rules, zone edits wired to
// them as `skywatch serve` does.
struct AlertingServer {
  explicit AlertingServer(alerts::AlertRules rules) {
    ServerOptions options;
    options.api.zones_changed = [slot = slot](std::vector<alerts::Zone> zones) {
      if (*slot) (*slot)->SetZones(std::move(zones));
    };
    s = std::make_unique<TestServer>(options);
    *slot = std::make_unique<alerts::AlertMonitor>(s->bus, rules, StoredZones(*s->store));
  }
  ~AlertingServer() {
    slot->reset();  // unsubscribes from the bus before the bus goes
    s.reset();
  }
  alerts::AlertMonitor& monitor() { return **slot; }

  std::shared_ptr<std::unique_ptr<alerts::AlertMonitor>> slot =
      std::make_shared<std::unique_ptr<alerts::AlertMonitor>>();
  std::unique_ptr<TestServer> s;
};

// Track 7 along y = 0 at 40 m, x = -30 + 5 t, 10 Hz: inside the tower
// (|x| <= 10) from frame 40 (t = 4 s).
// With `classes`, one such track per class (ids 7, 8, ...), each with
// class_score 0.9; without, track 7 unclassified (unknown, 1).
void PublishCrossing(events::EventBus& bus, int from, int to,
                     const std::vector<TargetClass>& classes = {}) {
  for (int f = from; f < to; ++f) {
    events::TrackUpdate u;
    u.frame = f;
    u.t = f * 0.1;
    for (std::size_t k = 0; k < std::max<std::size_t>(1, classes.size()); ++k) {
      events::TrackState s;
      s.id = 7 + static_cast<TrackId>(k);
      s.t = u.t;
      s.position = {-30 + 5 * u.t, 0, 40};
      s.velocity = {5, 0, 0};
      s.state = "confirmed";
      if (!classes.empty()) {
        s.target_class = classes[k];
        s.class_score = 0.9;
      }
      u.tracks.push_back(s);
    }
    bus.Publish(u);
  }
}

TEST(Zones, CreateListReplaceDeleteWithRoles) {
  AlertingServer a({});
  TestServer& s = *a.s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/zones", s.viewer).Json(), json::array());
  EXPECT_EQ(client.Request(verb::post, "/api/v1/zones", s.viewer, kTower).status, 403);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/zones", s.op, kTower).status, 403);
  const auto created = client.Request(verb::post, "/api/v1/zones", s.admin, kTower);
  ASSERT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(created.Json()["radius"], 10);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/zones", s.admin, kTower).status, 409);
  ASSERT_EQ(a.monitor().Zones().size(), 1u);  // the rules have it
  EXPECT_EQ(std::get<alerts::CylinderShape>(a.monitor().Zones()[0].shape).radius, 10);

  // PUT with the id from the path: created, then replaced.
  const std::string pad =
      R"({"type": "prism", "polygon": [[0, 0], [20, 0], [20, 5]], "z_min": 0, "z_max": 10})";
  EXPECT_EQ(client.Request(verb::put, "/api/v1/zones/pad", s.admin, pad).status, 201);
  const auto replaced =
      client.Request(verb::put, "/api/v1/zones/pad", s.admin,
                     R"({"id": "pad", "type": "cylinder", "center": [1, 2], "radius": 3, "z_min": 0,
          "z_max": 10})");
  ASSERT_EQ(replaced.status, 200) << replaced.body;
  const auto listed = client.Get("/api/v1/zones", s.viewer).Json();
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0]["id"], "pad");
  EXPECT_EQ(listed[0]["type"], "cylinder");
  EXPECT_EQ(listed[0]["center"], json::array({1, 2}));
  EXPECT_EQ(a.monitor().Zones().size(), 2u);

  EXPECT_EQ(client.Request(verb::delete_, "/api/v1/zones/pad", s.op).status, 403);
  EXPECT_EQ(client.Request(verb::delete_, "/api/v1/zones/pad", s.admin).status, 200);
  EXPECT_EQ(client.Request(verb::delete_, "/api/v1/zones/pad", s.admin).status, 404);
  EXPECT_EQ(client.Get("/api/v1/zones", s.viewer).Json().size(), 1u);
  EXPECT_EQ(a.monitor().Zones().size(), 1u);
  const auto audit = s.store->AuditLog(10);
  ASSERT_GE(audit.size(), 4u);
  EXPECT_EQ(audit[0].action, "zone.delete");
  EXPECT_EQ(audit[1].action, "zone.replace");
  EXPECT_EQ(audit[0].actor, "token 3 (test admin)");
}

TEST(Zones, BadZonesAre400NamingThePath) {
  AlertingServer a({});
  TestServer& s = *a.s;
  HttpClient client(s.port());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"id": "x", "type": "cone", "z_min": 0, "z_max": 1})", "type: expected"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1, "colour": "red"})",
       "colour: unknown key"},
      {R"({"id": "x", "type": "prism", "polygon": [[0, 0], [1], [1, 1]], "z_min": 0,
           "z_max": 1})",
       "polygon[1]: expected [x, y]"},
      {R"({"id": "x", "type": "prism", "polygon": [[0, 0], [10, 10], [10, 0], [0, 20]],
           "z_min": 0, "z_max": 1})",
       "not a simple polygon"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 5,
           "z_max": 1})",
       "z_min must be below z_max"},
      {R"({"id": "a b", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1})",
       "id: expected 1 to 64"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1, "classes": ["drone", "plane"]})",
       "classes[1]: expected one of"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1, "classes": []})",
       "classes: expected at least one"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1, "classes": ["bird", "bird"]})",
       "classes[1]: \"bird\" given twice"},
      {R"({"id": "x", "type": "cylinder", "center": [0, 0], "radius": 1, "z_min": 0,
           "z_max": 1, "unknown_min_score": 1.5})",
       "unknown_min_score"},
      {R"([1, 2])", "expected an object"},
      {R"({"id": )", "invalid JSON"},
  };
  for (const auto& [body, expected] : cases) {
    const auto r = client.Request(verb::post, "/api/v1/zones", s.admin, body);
    EXPECT_EQ(r.status, 400) << body;
    const std::string error = r.Json().value("error", "");
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  }
  const auto mismatch = client.Request(verb::put, "/api/v1/zones/other", s.admin, kTower);
  EXPECT_EQ(mismatch.status, 400);
  EXPECT_TRUE(s.store->Zones().empty());
  EXPECT_TRUE(a.monitor().Zones().empty());
  EXPECT_TRUE(s.Healthy());
}

TEST(Zones, ACrossingTrackRaisesStoredStreamedAcknowledgeableAlerts) {
  alerts::AlertRules rules;
  rules.predict_horizon_s = 2.55;
  rules.loiter_s = 3;
  AlertingServer a(rules);
  TestServer& s = *a.s;
  HttpClient client(s.port());
  ASSERT_EQ(client.Request(verb::post, "/api/v1/zones", s.admin, kTower).status, 201);
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  // Publish once the hub has joined this client (the snapshot's health):
  // an alert stored while the client joins comes both in the snapshot and
  // live (clients key alerts by id; docs/server.md), which this count would
  // take for two.
  ASSERT_TRUE(ws.ReadType("health", std::chrono::seconds(3)));
  PublishCrossing(s.bus, 0, 120);

  // The stream: predicted entry (frame 15), entry (frame 40), loiter (frame 70).
  std::vector<json> streamed;
  while (streamed.size() < 3) {
    const auto m = ws.ReadType("alert", std::chrono::seconds(3));
    ASSERT_TRUE(m) << "got " << streamed.size() << " alerts";
    streamed.push_back(*m);
  }
  EXPECT_EQ(streamed[0]["kind"], "predicted_entry");
  EXPECT_NEAR(streamed[0]["t"].get<double>(), 1.5, 1e-9);
  EXPECT_EQ(streamed[1]["kind"], "zone_entry");
  EXPECT_NEAR(streamed[1]["t"].get<double>(), 4.0, 1e-9);
  EXPECT_EQ(streamed[2]["kind"], "loiter");
  EXPECT_NEAR(streamed[2]["t"].get<double>(), 7.0, 1e-9);
  for (const auto& m : streamed) {
    EXPECT_EQ(m["zone"], "tower");
    EXPECT_EQ(m["track_id"], 7);
    EXPECT_EQ(m["acknowledged"], false);
  }

  // Stored with the store's ids, newest first, exactly three (de-duplicated).
  const auto stored = client.Get("/api/v1/alerts", s.viewer).Json();
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(stored[2]["kind"], "predicted_entry");
  EXPECT_EQ(stored[1]["id"], streamed[1]["id"]);

  // Acknowledge the entry: the stream carries it again, acknowledged.
  const std::string id = std::to_string(streamed[1]["id"].get<int>());
  const auto ack = client.Request(verb::post, "/api/v1/alerts/" + id + "/ack", s.op);
  ASSERT_EQ(ack.status, 200) << ack.body;
  const auto again = ws.ReadType("alert", std::chrono::seconds(3));
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)["id"], streamed[1]["id"]);
  EXPECT_EQ((*again)["acknowledged"], true);
  EXPECT_EQ((*again)["acknowledged_by"], "token 2 (test operator)");
}

// Alert rules by class through the API: the default zone alerts on the
// drone and the unknown track, never on the bird or the aircraft; a zone
// given "classes": ["bird"] alerts on the bird alone. GET answers the rule.
TEST(Zones, AlertsByClassNeverOnBirdsByDefault) {
  alerts::AlertRules rules;
  rules.predict_horizon_s = 0;
  rules.loiter_s = 0;
  AlertingServer a(rules);
  TestServer& s = *a.s;
  HttpClient client(s.port());
  ASSERT_EQ(client.Request(verb::post, "/api/v1/zones", s.admin, kTower).status, 201);
  const auto bird_zone = client.Request(
      verb::post, "/api/v1/zones", s.admin,
      R"({"id": "lake", "type": "cylinder", "center": [0, 0], "radius": 10, "z_min": 20,
          "z_max": 60, "classes": ["bird"], "unknown_min_score": 0.8})");
  ASSERT_EQ(bird_zone.status, 201) << bird_zone.body;
  EXPECT_EQ(bird_zone.Json()["classes"], json::array({"bird"}));
  EXPECT_EQ(bird_zone.Json()["unknown_min_score"], 0.8);
  const auto listed = client.Get("/api/v1/zones", s.viewer).Json();
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[1]["id"], "tower");
  EXPECT_EQ(listed[1]["classes"], json::array({"drone", "unknown"}));
  EXPECT_EQ(listed[1]["unknown_min_score"], 0.5);

  // Tracks 7..10: drone, bird, aircraft, unknown.
  PublishCrossing(
      s.bus, 0, 60,
      {TargetClass::kDrone, TargetClass::kBird, TargetClass::kAircraft, TargetClass::kUnknown});
  ASSERT_TRUE(WaitFor([&] { return a.monitor().alerts_raised() == 3; }));
  s.store->Flush();
  std::map<std::string, std::vector<int>> by_zone;
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/alerts", s.viewer).Json().size() == 3; }));
  for (const auto& alert : client.Get("/api/v1/alerts", s.viewer).Json())
    by_zone[alert["zone"]].push_back(alert["track_id"].get<int>());
  std::sort(by_zone["tower"].begin(), by_zone["tower"].end());
  EXPECT_EQ(by_zone["tower"], (std::vector<int>{7, 10}));
  EXPECT_EQ(by_zone["lake"], (std::vector<int>{8}));
}

TEST(Zones, EditsReachTheRulesAndTheStream) {
  alerts::AlertRules rules;
  rules.predict_horizon_s = 0;
  AlertingServer a(rules);
  TestServer& s = *a.s;
  HttpClient client(s.port());
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  // Go on once the hub has joined this client (the snapshot's health): a
  // zone stored while it joins is only in its snapshot, never a "zones"
  // message (this failed once under ASan at -j2).
  ASSERT_TRUE(ws.ReadType("health", std::chrono::seconds(3)));
  PublishCrossing(s.bus, 0, 50);  // inside from frame 40, but no zone yet
  s.store->Flush();
  ASSERT_TRUE(WaitFor([&] { return s.server->metrics().track_updates == 50; }));
  EXPECT_TRUE(client.Get("/api/v1/alerts", s.viewer).Json().empty());

  ASSERT_EQ(client.Request(verb::put, "/api/v1/zones/tower", s.admin, kTower).status, 201);
  const auto zones = ws.ReadType("zones", std::chrono::seconds(3));
  ASSERT_TRUE(zones);
  ASSERT_EQ((*zones)["zones"].size(), 1u);
  EXPECT_EQ((*zones)["zones"][0]["id"], "tower");
  PublishCrossing(s.bus, 50, 51);  // the next frame set sees the zone
  const auto alert = ws.ReadType("alert", std::chrono::seconds(3));
  ASSERT_TRUE(alert);
  EXPECT_EQ((*alert)["kind"], "zone_entry");
  EXPECT_NEAR((*alert)["t"].get<double>(), 5.0, 1e-9);

  ASSERT_EQ(client.Request(verb::delete_, "/api/v1/zones/tower", s.admin).status, 200);
  PublishCrossing(s.bus, 51, 60);
  EXPECT_EQ(a.monitor().alerts_raised(), 1);
}

}  // namespace
}  // namespace skywatch::server::testing
