// Incidents group the alerts of tracks close in time and space
// (db::IncidentGrouping, docs/evidence.md "Incidents"), from real engine
// events: track updates on the bus, the zone rules' AlertMonitor raising the
// alerts, the server's hub storing them. Acknowledging an incident
// acknowledges its alerts and acknowledging its last open alert acknowledges
// it, both told on the stream; a connecting client gets the open incidents.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "engine/alerts/alert_monitor.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// A long field along x: every track below flies into it along +y.
alerts::Zone Field() {
  return {"field", alerts::PrismShape{{{-100, 0}, {1000, 0}, {1000, 200}, {-100, 200}}}, 0, 120};
}

alerts::AlertRules EntryOnly() {
  alerts::AlertRules rules;
  rules.predict_horizon_s = 0;  // zone entries only: one alert per track
  rules.loiter_s = 0;
  return rules;
}

// Tracks at x (m) flying north at 5 m/s from y = -10 (outside) into the
// field, over 4 s from t0: each enters at t0 + 2 s.
void Fly(events::EventBus& bus, double t0, const std::vector<std::pair<TrackId, double>>& tracks) {
  for (int f = 0; f <= 40; ++f) {
    events::TrackUpdate update;
    update.frame = static_cast<std::int64_t>(t0 * 10) + f;
    update.t = t0 + 0.1 * f;
    for (const auto& [id, x] : tracks) {
      events::TrackState s;
      s.id = id;
      s.t = update.t;
      s.position = {x, -10 + 5 * 0.1 * f, 40};
      s.velocity = {0, 5, 0};
      s.state = "confirmed";
      s.target_class = TargetClass::kDrone;
      s.class_score = 0.9;
      update.tracks.push_back(s);
    }
    bus.Publish(update);
  }
}

// incident id -> its track ids, from the alerts as GET /alerts lists them.
std::map<std::int64_t, std::set<TrackId>> IncidentsOfAlerts(const json& alerts) {
  std::map<std::int64_t, std::set<TrackId>> out;
  for (const auto& a : alerts)
    out[a.at("incident_id").get<std::int64_t>()].insert(a.at("track_id").get<TrackId>());
  return out;
}

HttpResult Post(HttpClient& http, const std::string& target, const std::string& body,
                const std::string& token) {
  return http.Request(http::verb::post, target, token, body);
}

json WaitForAlerts(HttpClient& http, const std::string& token, std::size_t n) {
  json alerts;
  for (int i = 0; i < 200; ++i) {
    alerts = http.Get("/api/v1/alerts", token).Json();
    if (alerts.size() >= n) break;
    std::this_thread::sleep_for(20ms);
  }
  return alerts;
}

TEST(IncidentGrouping, ASwarmIsOneIncidentFarOrLaterTracksTheirOwn) {
  TestServer s;
  alerts::AlertMonitor monitor(s.bus, EntryOnly(), {Field()});
  HttpClient http(s.port());
  // Tracks 1, 2, 3 side by side 20 m apart (a swarm), track 4 600 m away,
  // all entering at t = 12; track 5 where the swarm was, 60 s later.
  Fly(s.bus, 10, {{1, 0}, {2, 20}, {3, 40}, {4, 600}});
  Fly(s.bus, 70, {{5, 10}});
  const json alerts = WaitForAlerts(http, s.viewer, 5);
  ASSERT_EQ(alerts.size(), 5u) << alerts.dump();
  for (const auto& a : alerts) {
    EXPECT_EQ(a["kind"], "zone_entry");
    ASSERT_TRUE(a.contains("position")) << a.dump();
    EXPECT_NEAR(a["position"][1].get<double>(), 0, 0.6);  // where it crossed the fence
  }
  const auto incidents = IncidentsOfAlerts(alerts);
  ASSERT_EQ(incidents.size(), 3u);
  std::set<std::set<TrackId>> groups;
  for (const auto& [id, tracks] : incidents) groups.insert(tracks);
  EXPECT_EQ(groups, (std::set<std::set<TrackId>>{{1, 2, 3}, {4}, {5}}));

  // The swarm's incident lists its tracks, each with its own alert.
  std::int64_t swarm = 0;
  for (const auto& [id, tracks] : incidents)
    if (tracks.size() == 3) swarm = id;
  const json details = http.Get("/api/v1/incidents/" + std::to_string(swarm), s.viewer).Json();
  EXPECT_EQ(details["track_ids"], json::array({1, 2, 3}));
  EXPECT_EQ(details["alerts"].size(), 3u);
  ASSERT_EQ(details["tracks"].size(), 3u);
  EXPECT_EQ(details["track_id"], details["tracks"][0]["track_id"]);
  EXPECT_EQ(details["path"], details["tracks"][0]["path"]);
  EXPECT_NEAR(details["first_t"].get<double>(), 12, 0.15);
  EXPECT_NEAR(details["last_t"].get<double>(), 12, 0.15);
  // GET /incidents?track= finds it by any of its tracks.
  const json by_track = http.Get("/api/v1/incidents?track=3", s.viewer).Json();
  ASSERT_EQ(by_track.size(), 1u);
  EXPECT_EQ(by_track[0]["id"], swarm);
}

TEST(IncidentGrouping, AcknowledgementsOfAnIncidentAndItsAlertsAreOneOnTheStream) {
  TestServer s;
  alerts::AlertMonitor monitor(s.bus, EntryOnly(), {Field()});
  HttpClient http(s.port());
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  ASSERT_TRUE(ws.ReadType("health", 3s));
  Fly(s.bus, 10, {{1, 0}, {2, 15}});
  Fly(s.bus, 100, {{3, 0}, {4, 15}});
  const json alerts = WaitForAlerts(http, s.viewer, 4);
  ASSERT_EQ(alerts.size(), 4u);
  std::map<TrackId, json> by_track;
  for (const auto& a : alerts) by_track[a["track_id"].get<TrackId>()] = a;
  const std::int64_t first = by_track[1]["incident_id"], second = by_track[3]["incident_id"];
  ASSERT_EQ(by_track[2]["incident_id"], first);
  ASSERT_EQ(by_track[4]["incident_id"], second);
  ASSERT_NE(first, second);

  // A connecting console gets both open incidents in its snapshot.
  {
    WsClient late(s.port(), "/api/v1/stream", s.viewer);
    std::set<std::int64_t> open;
    for (int i = 0; i < 20 && open.size() < 2; ++i) {
      const auto m = late.ReadType("incident", 3s);
      if (!m) break;
      EXPECT_EQ((*m)["incident"]["acknowledged"], false);
      open.insert((*m)["id"].get<std::int64_t>());
    }
    EXPECT_EQ(open, (std::set<std::int64_t>{first, second}));
  }

  // The incident's acknowledgement: both its alerts acknowledged, on the
  // stream (after the alerts' earlier, unacknowledged messages: skipped;
  // a read that times out closes the client, so none is waited out) and in
  // GET /alerts.
  ASSERT_EQ(Post(http, "/api/v1/incidents/" + std::to_string(first) + "/ack", "", s.op).status,
            200);
  std::set<std::int64_t> acked;
  for (int i = 0; i < 50 && acked.size() < 2; ++i) {
    const auto m = ws.ReadType("alert", 5s);
    if (!m) break;
    if ((*m)["acknowledged"] != true) continue;
    EXPECT_EQ((*m)["incident_id"], first) << m->dump();
    acked.insert((*m)["id"].get<std::int64_t>());
  }
  EXPECT_EQ(acked, (std::set<std::int64_t>{by_track[1]["id"], by_track[2]["id"]}));
  for (const auto& a : http.Get("/api/v1/alerts", s.viewer).Json()) {
    EXPECT_EQ(a["acknowledged"], a["incident_id"] == first) << a.dump();
    if (a["incident_id"] == first) {
      EXPECT_NE(a["acknowledged_by"].get<std::string>().find("test operator"), std::string::npos);
    }
  }

  // The second incident's alerts one by one: open after the first, the
  // incident acknowledged with the last (its `incident` message says so).
  const std::string second_path = "/api/v1/incidents/" + std::to_string(second);
  const auto ack_alert = [&](const json& a) {
    return Post(http, "/api/v1/alerts/" + std::to_string(a["id"].get<std::int64_t>()) + "/ack", "",
                s.op);
  };
  ASSERT_EQ(ack_alert(by_track[3]).status, 200);
  EXPECT_EQ(http.Get(second_path, s.viewer).Json()["acknowledged"], false);
  ASSERT_EQ(ack_alert(by_track[4]).status, 200);
  json closed;
  for (int i = 0; i < 50 && closed.is_null(); ++i) {
    const auto m = ws.ReadType("incident", 5s);
    if (!m) break;
    if ((*m)["id"] == second && (*m)["incident"]["acknowledged"] == true) closed = (*m)["incident"];
  }
  ASSERT_FALSE(closed.is_null()) << "no incident message said incident " << second
                                 << " is acknowledged";
  EXPECT_NE(closed.value("acknowledged_by", "").find("test operator"), std::string::npos);
  EXPECT_EQ(http.Get(second_path, s.viewer).Json()["acknowledged"], true);
  // Acknowledged now: its incident is refused a second acknowledgement.
  EXPECT_EQ(Post(http, second_path + "/ack", "", s.op).status, 409);
}

}  // namespace
}  // namespace skywatch::server::testing
