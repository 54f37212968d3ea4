// The stream's `incident` message (docs/server.md "WebSocket"): an alert's
// incident is created, then updated by the track's next alert, its evidence
// and every change through the incident routes, and deleted; alerts carry
// their incident_id; GET /incidents/{id} says what the caller's role may do.
#include <gtest/gtest.h>

#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

events::Evidence Snapshot(TrackId track, double t, const std::string& camera) {
  events::Evidence evidence;
  evidence.track_id = track;
  evidence.t = t;
  events::EvidenceMedia m;
  m.camera = camera;
  m.kind = "snapshot";
  m.content_type = "image/jpeg";
  m.extension = "jpg";
  m.t = t;
  m.bytes = std::make_shared<const std::string>(std::string(200, 's'));
  evidence.media.push_back(m);
  m.kind = "clip";
  m.content_type = "video/webm";
  m.extension = "webm";
  m.bytes = std::make_shared<const std::string>(std::string(500, 'c'));
  evidence.media.push_back(m);
  return evidence;
}

TEST(IncidentStream, CreatedUpdatedByAlertsEvidenceAndRoutesThenDeleted) {
  TestServer s;
  HttpClient http(s.port());
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  ASSERT_TRUE(ws.ReadType("health", 3s));  // joined

  events::Alert alert;
  alert.kind = "zone_entry";
  alert.track_id = 4;
  alert.zone = "tower";
  alert.t = 10;
  s.bus.Publish(alert);
  const auto first = ws.ReadType("alert", 3s);
  ASSERT_TRUE(first);
  ASSERT_TRUE(first->contains("incident_id"));
  const std::int64_t id = (*first)["incident_id"];
  const auto created = ws.ReadType("incident", 3s);
  ASSERT_TRUE(created);
  EXPECT_EQ((*created)["event"], "created");
  EXPECT_EQ((*created)["id"], id);
  EXPECT_EQ((*created)["incident"]["track_id"], 4);
  EXPECT_EQ((*created)["incident"]["alert_count"], 1);
  EXPECT_EQ((*created)["incident"]["media_count"], 0);
  EXPECT_FALSE((*created)["incident"].contains("thumbnail"));

  // The track's next alert within the incident gap: the same incident.
  alert.kind = "loiter";
  alert.t = 40;
  s.bus.Publish(alert);
  const auto second = ws.ReadType("alert", 3s);
  ASSERT_TRUE(second);
  EXPECT_EQ((*second)["incident_id"], id);
  const auto again = ws.ReadType("incident", 3s);
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)["event"], "updated");
  EXPECT_EQ((*again)["incident"]["alert_count"], 2);
  EXPECT_DOUBLE_EQ((*again)["incident"]["last_t"].get<double>(), 40.0);

  // Its evidence: one update with both media and the snapshot as thumbnail.
  s.bus.Publish(Snapshot(4, 11, "cam2"));
  const auto evidence = ws.ReadType("incident", 3s);
  ASSERT_TRUE(evidence);
  EXPECT_EQ((*evidence)["event"], "updated");
  EXPECT_EQ((*evidence)["incident"]["media_count"], 2);
  EXPECT_EQ((*evidence)["incident"]["media_bytes"], 700);
  const json details = http.Get("/api/v1/incidents/" + std::to_string(id), s.viewer).Json();
  std::string snapshot_url;
  for (const auto& m : details["media"])
    if (m["kind"] == "snapshot") snapshot_url = m["url"];
  ASSERT_FALSE(snapshot_url.empty());
  EXPECT_EQ((*evidence)["incident"]["thumbnail"], snapshot_url);
  // The list and the message agree.
  EXPECT_EQ(http.Get("/api/v1/incidents", s.viewer).Json()[0], (*evidence)["incident"]);

  // What each role may do, as the console shows it.
  for (const auto& [token, edit, remove] :
       {std::tuple{s.viewer, false, false}, {s.op, true, false}, {s.admin, true, true}}) {
    const json j = http.Get("/api/v1/incidents/" + std::to_string(id), token).Json();
    EXPECT_EQ(j["may_edit"], edit);
    EXPECT_EQ(j["may_delete"], remove);
  }

  // Notes, acknowledgement and export through the routes are streamed.
  const std::string path = "/api/v1/incidents/" + std::to_string(id);
  ASSERT_EQ(
      http.Request(http::verb::put, path + "/notes", s.op, R"({"notes": "two rotors"})").status,
      200);
  const auto noted = ws.ReadType("incident", 3s);
  ASSERT_TRUE(noted);
  EXPECT_EQ((*noted)["event"], "updated");
  EXPECT_EQ((*noted)["incident"]["notes"], "two rotors");
  ASSERT_EQ(http.Request(http::verb::post, path + "/ack", s.op).status, 200);
  const auto acked = ws.ReadType("incident", 3s);
  ASSERT_TRUE(acked);
  EXPECT_EQ((*acked)["incident"]["acknowledged"], true);
  EXPECT_NE((*acked)["incident"]["acknowledged_by"].get<std::string>().find("test operator"),
            std::string::npos);
  ASSERT_EQ(http.Get(path + "/export", s.op).status, 200);
  const auto exported = ws.ReadType("incident", 3s);
  ASSERT_TRUE(exported);
  EXPECT_EQ((*exported)["incident"]["exported"], true);
  // A refused change (a viewer's notes) streams nothing: the next incident
  // message is the deletion.
  EXPECT_EQ(http.Request(http::verb::put, path + "/notes", s.viewer, R"({"notes": "x"})").status,
            403);
  ASSERT_EQ(http.Request(http::verb::delete_, path, s.admin).status, 200);
  const auto deleted = ws.ReadType("incident", 3s);
  ASSERT_TRUE(deleted);
  EXPECT_EQ((*deleted)["event"], "deleted");
  EXPECT_EQ((*deleted)["id"], id);
  EXPECT_FALSE(deleted->contains("incident"));

  // Evidence of a track without a stored alert makes an incident of its own.
  s.bus.Publish(Snapshot(9, 100, "cam1"));
  const auto lone = ws.ReadType("incident", 3s);
  ASSERT_TRUE(lone);
  EXPECT_EQ((*lone)["event"], "created");
  EXPECT_NE((*lone)["id"], id);
  EXPECT_EQ((*lone)["incident"]["track_id"], 9);
  EXPECT_EQ((*lone)["incident"]["alert_count"], 0);
  EXPECT_EQ((*lone)["incident"]["media_count"], 2);
}

// A medium is served only under its own incident, only by its id: another
// incident's medium, a name, a path or an encoded one are 404 (a NUL in the
// target is a bad request, 400).
TEST(IncidentStream, MediaOnlyUnderTheirOwnIncident) {
  TestServer s;
  HttpClient http(s.port());
  s.bus.Publish(Snapshot(1, 10, "cam1"));
  s.bus.Publish(Snapshot(2, 5000, "cam2"));  // another track, much later: its own incident
  json incidents;
  ASSERT_TRUE(WaitFor([&] {
    incidents = http.Get("/api/v1/incidents", s.viewer).Json();
    return incidents.size() == 2 && incidents[0]["media_count"] == 2 &&
           incidents[1]["media_count"] == 2;
  }));
  const std::string a = "/api/v1/incidents/" + std::to_string(incidents[0]["id"].get<int>());
  const std::string b = "/api/v1/incidents/" + std::to_string(incidents[1]["id"].get<int>());
  const json media_b = http.Get(b, s.viewer).Json()["media"];
  ASSERT_EQ(media_b.size(), 2u);
  const std::string id_b = std::to_string(media_b[0]["id"].get<int>());
  EXPECT_EQ(http.Get(b + "/media/" + id_b, s.viewer).status, 200);
  for (const std::string& target :
       {a + "/media/" + id_b, a + "/media/" + media_b[0]["file"].get<std::string>(),
        a + "/media/..%2f" + id_b, a + "/media/%2e%2e", b + "/media/" + id_b + "%00"}) {
    const auto r = http.Get(target, s.viewer);
    EXPECT_TRUE(r.status == 404 || r.status == 400) << target << ": " << r.status;
    EXPECT_EQ(r.body.find(std::string(200, 's')), std::string::npos) << target;
  }
}

}  // namespace
}  // namespace skywatch::server::testing
