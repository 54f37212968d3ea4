// docs/openapi.yaml against the real server: every documented operation is a
// route of the server and the other way round, and real responses (status
// codes, required fields, types) match what the document says.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "engine/guidance/recovery_controller.h"
#include "engine/guidance/sim_vehicle.h"
#include "tests/server/openapi_spec.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using nlohmann::json;

json LoadSpec() { return LoadOpenApi(SKYWATCH_OPENAPI); }

TEST(MiniYaml, ParsesTheSubset) {
  const json j = MiniYaml::Parse(
      "# c\na: 1\nb:\n  c: \"x: y\"\n  d: [p, q]\nl:\n  - k: v\n    m: 2.5\n  - plain\n"
      "\"200\":\n  e: true\n");
  EXPECT_EQ(j["a"], 1);
  EXPECT_EQ(j["b"]["c"], "x: y");
  EXPECT_EQ(j["b"]["d"], (json{"p", "q"}));
  EXPECT_EQ(j["l"][0]["m"], 2.5);
  EXPECT_EQ(j["l"][1], "plain");
  EXPECT_EQ(j["200"]["e"], true);
  EXPECT_THROW(MiniYaml::Parse("a:\n  b: 1\n    c: 2\n"), std::runtime_error);
}

TEST(OpenApi, EveryRouteIsDocumentedAndEveryDocumentedRouteExists) {
  const json spec = LoadSpec();
  TestServer s;
  std::set<std::string> server_ops, doc_ops;
  const std::vector<RouteInfo> routes = s.server->api().Routes();  // a copy: one vector
  for (const auto& r : routes) server_ops.insert(r.method + " " + r.path);
  ForEachOperation(
      spec, "", [&](const std::string& path, const std::string& method, const json& op) {
        std::string upper = method;
        for (auto& c : upper) c = static_cast<char>(std::toupper(c));
        doc_ops.insert(upper + " " + path);
        const bool open = op.contains("security") && op["security"].empty();
        const auto route = std::find_if(routes.begin(), routes.end(), [&](const RouteInfo& r) {
          return r.method == upper && r.path == path;
        });
        if (route != routes.end()) {
          EXPECT_EQ(open, route->min_role == Role::kNone) << upper << " " << path;
        }
      });
  EXPECT_EQ(server_ops, doc_ops);
}

TEST(OpenApi, RealResponsesMatchTheDocument) {
  const json spec = LoadSpec();
  const Validator validator(spec);
  ServerOptions options;
  options.body_limit = 16 << 10;  // small, so that a 413 needs only a small request
  options.api.site_origin = GeodeticPoint{51.1789, -1.8262, 100.0};  // for /tracks/geojson
  TestServer s(options);
  // A recovery controller (a simulated vehicle) for the /recovery routes.
  guidance::SimulatedVehicle vehicle({});
  guidance::RecoveryController recovery(s.bus, vehicle, {});
  s.server->api().recovery().SetController(&recovery);
  // Some data, so that arrays are not empty and every schema is exercised.
  auto tracks = MakeTracks(5, 2);
  tracks.tracks[0].covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};  // certain: can start
  s.bus.Publish(tracks);
  events::HealthUpdate health;
  health.fps = 20;
  health.cameras = {{"cam1", "ok", 20, 0, 0.05}};
  health.stages = {{"track", 1.0, 2.0}};
  // A scaled-out site's additions (docs/scale-out.md), so that their schema is checked.
  health.nodes = {{"e1", "online", 0.25, 100, 0, {"cam1"}}};
  health.split_latency = events::SplitLatency{100, 0.5, 2.0, 3.0};
  s.bus.Publish(health);
  events::Alert alert;
  alert.kind = "zone_entry";
  alert.track_id = 1;
  alert.zone = "z";
  s.bus.Publish(alert);
  // Another track's alert: incident 2 (acknowledging alert 1 below also
  // acknowledges incident 1, its only alert's; incident 2 is acknowledged
  // through its own route).
  alert.track_id = 2;
  s.bus.Publish(alert);
  // The engine's evidence of that alert's track: one snapshot (incident 1, medium 1).
  events::Evidence evidence;
  evidence.track_id = 1;
  events::EvidenceMedia snapshot;
  snapshot.camera = "cam1";
  snapshot.kind = "snapshot";
  snapshot.content_type = "image/jpeg";
  snapshot.extension = "jpg";
  snapshot.bytes = std::make_shared<const std::string>(std::string(300, 'j'));
  evidence.media.push_back(snapshot);
  s.bus.Publish(evidence);
  // An image of a camera ("camx") that the rig PUT below does not have.
  events::CameraImage image;
  image.camera = "camx";
  image.frame = 3;
  image.jpeg = std::make_shared<const std::string>("\xff\xd8 not really a jpeg");
  s.bus.Publish(image);
  HttpClient client(s.port());
  ASSERT_TRUE(WaitFor([&] {
    return client.Get("/api/v1/alerts", s.viewer).Json().size() == 2 &&
           client.Get("/api/v1/health").Json()["engine"] == "running" &&
           s.store->GetMedia(1).has_value();
  }));
  s.store->Flush();
  const std::string rig =
      R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole", "width": 640,
          "height": 480, "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240}}]})";

  const std::string kZone =
      R"({"id": "tower", "type": "cylinder", "center": [5, -17.5], "radius": 8, "z_min": 0,
          "z_max": 80})";
  const std::string kPrism =
      R"({"id": "pad", "type": "prism", "polygon": [[0, 0], [10, 0], [10, 10]], "z_min": 0,
          "z_max": 30})";
  // Two posed pinholes 10 m apart looking up: covered cells and blind ones.
  const std::string kPlan =
      R"({"rig": {"version": 1, "cameras": [
          {"id": "a", "model": "pinhole", "width": 640, "height": 480,
           "intrinsics": {"fx": 300, "fy": 300, "cx": 320, "cy": 240},
           "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}},
          {"id": "b", "model": "pinhole", "width": 640, "height": 480,
           "intrinsics": {"fx": 300, "fy": 300, "cx": 320, "cy": 240},
           "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [10,0,0]}}]},
          "options": {"grid": 6, "altitudes_m": [20, 60], "extent_m": 100, "suggest": true}})";
  struct Call {
    std::string method, doc_path, target, token, body;
  };
  const std::string v = s.viewer, o = s.op, a = s.admin;
  const std::vector<Call> calls = {
      {"get", "/health", "/health", "", ""},
      {"get", "/tracks", "/tracks", v, ""},
      {"get", "/tracks", "/tracks", "", ""},
      {"get", "/tracks/geojson", "/tracks/geojson", v, ""},
      {"get", "/tracks/geojson", "/tracks/geojson", "", ""},
      {"get", "/site", "/site", v, ""},
      {"get", "/site", "/site", "", ""},
      {"get", "/tracks/history", "/tracks/history?from=0&to=100", v, ""},
      {"get", "/tracks/history", "/tracks/history?from=0&to=100&id=2&limit=3", v, ""},
      {"get", "/tracks/history", "/tracks/history?from=x", v, ""},
      {"get", "/tracks/history", "/tracks/history?from=0&to=1", "", ""},
      {"get", "/alerts", "/alerts", v, ""},
      {"get", "/alerts", "/alerts", "", ""},
      {"post", "/alerts/{id}/ack", "/alerts/1/ack", v, ""},
      {"post", "/alerts/{id}/ack", "/alerts/1/ack", o, ""},
      {"post", "/alerts/{id}/ack", "/alerts/1/ack", o, ""},
      {"post", "/alerts/{id}/ack", "/alerts/77/ack", o, ""},
      {"post", "/alerts/{id}/ack", "/alerts/1/ack", "", ""},
      {"get", "/rig", "/rig", v, ""},
      {"put", "/rig", "/rig", a, rig},
      {"put", "/rig", "/rig", a, "{}"},
      {"put", "/rig", "/rig", o, rig},
      {"put", "/rig", "/rig", "", rig},
      {"put", "/rig", "/rig", a, std::string(20 << 10, ' ')},
      {"get", "/rig", "/rig", v, ""},
      {"get", "/rig", "/rig", "", ""},
      {"post", "/plan", "/plan", v, kPlan},
      {"post", "/plan", "/plan", v, R"({"rig": )" + rig + R"(, "options": {"grid": 0}})"},
      {"post", "/plan", "/plan", "", kPlan},
      {"get", "/rig/versions", "/rig/versions", v, ""},
      {"get", "/rig/versions", "/rig/versions", "", ""},
      {"get", "/stream", "/stream", v, ""},
      {"get", "/stream", "/stream", "", ""},
      {"get", "/metrics", "/metrics", v, ""},
      {"get", "/metrics", "/metrics", "", ""},
      {"get", "/tokens", "/tokens", a, ""},
      {"get", "/tokens", "/tokens", v, ""},
      {"get", "/tokens", "/tokens", "", ""},
      {"post", "/tokens", "/tokens", a, R"({"role": "viewer", "label": "x"})"},
      {"post", "/tokens", "/tokens", a, R"({"role": 5})"},
      {"post", "/tokens", "/tokens", o, R"({"role": "viewer"})"},
      {"post", "/tokens", "/tokens", "", R"({"role": "viewer"})"},
      {"delete", "/tokens/{id}", "/tokens/4", a, ""},
      {"delete", "/tokens/{id}", "/tokens/4", a, ""},
      {"delete", "/tokens/{id}", "/tokens/1", o, ""},
      {"delete", "/tokens/{id}", "/tokens/1", "", ""},
      {"get", "/zones", "/zones", v, ""},
      {"get", "/zones", "/zones", "", ""},
      {"post", "/zones", "/zones", a, kZone},
      {"post", "/zones", "/zones", a, kZone},
      {"post", "/zones", "/zones", a, R"({"id": "x", "type": "cone"})"},
      {"post", "/zones", "/zones", o, kZone},
      {"post", "/zones", "/zones", "", kZone},
      {"put", "/zones/{id}", "/zones/pad", a, kPrism},
      {"put", "/zones/{id}", "/zones/pad", a, kPrism},
      {"put", "/zones/{id}", "/zones/other", a, kPrism},
      {"put", "/zones/{id}", "/zones/pad", o, kPrism},
      {"put", "/zones/{id}", "/zones/pad", "", kPrism},
      {"get", "/zones", "/zones", v, ""},
      {"delete", "/zones/{id}", "/zones/tower", a, ""},
      {"delete", "/zones/{id}", "/zones/tower", a, ""},
      {"delete", "/zones/{id}", "/zones/pad", o, ""},
      {"delete", "/zones/{id}", "/zones/pad", "", ""},
      {"get", "/audit", "/audit", a, ""},
      {"get", "/audit", "/audit", o, ""},
      {"get", "/audit", "/audit", "", ""},
      {"get", "/cameras/{id}/image", "/cameras/camx/image", v, ""},
      {"get", "/cameras/{id}/image", "/cameras/cam1/image", v, ""},  // in the rig, no image: 204
      {"get", "/cameras/{id}/image", "/cameras/nocam/image", v, ""},
      {"get", "/cameras/{id}/image", "/cameras/camx/image", "", ""},
      {"get", "/recovery", "/recovery", v, ""},
      {"get", "/recovery", "/recovery", "", ""},
      {"post", "/recovery/arm", "/recovery/arm", o, R"({"track_id": 77})"},
      {"post", "/recovery/start", "/recovery/start", o, ""},
      {"post", "/recovery/arm", "/recovery/arm", o, R"({"track_id": "1"})"},
      {"post", "/recovery/arm", "/recovery/arm", v, R"({"track_id": 1})"},
      {"post", "/recovery/arm", "/recovery/arm", "", R"({"track_id": 1})"},
      {"post", "/recovery/arm", "/recovery/arm", o, R"({"track_id": 1})"},
      {"post", "/recovery/start", "/recovery/start", v, ""},
      {"post", "/recovery/start", "/recovery/start", "", ""},
      {"post", "/recovery/start", "/recovery/start", a, ""},
      {"get", "/recovery", "/recovery", v, ""},
      {"post", "/recovery/abort", "/recovery/abort", v, ""},
      {"post", "/recovery/abort", "/recovery/abort", "", ""},
      {"get", "/incidents", "/incidents", v, ""},
      {"get", "/incidents", "/incidents?track=1&from=-5&to=5&acknowledged=false&limit=3", v, ""},
      {"get", "/incidents", "/incidents?acknowledged=maybe", v, ""},
      {"get", "/incidents", "/incidents", "", ""},
      {"get", "/incidents/{id}", "/incidents/1", v, ""},
      {"get", "/incidents/{id}", "/incidents/99", v, ""},
      {"get", "/incidents/{id}", "/incidents/1", "", ""},
      {"get", "/incidents/{id}/media/{media_id}", "/incidents/1/media/1", v, ""},
      {"get", "/incidents/{id}/media/{media_id}", "/incidents/1/media/1?access_token=" + v, "", ""},
      {"get", "/incidents/{id}/media/{media_id}", "/incidents/2/media/1", v, ""},
      {"get", "/incidents/{id}/media/{media_id}", "/incidents/1/media/..", v, ""},
      {"get", "/incidents/{id}/media/{media_id}", "/incidents/1/media/1", "", ""},
      {"post", "/incidents/{id}/ack", "/incidents/2/ack", v, ""},
      {"post", "/incidents/{id}/ack", "/incidents/2/ack", o, ""},
      {"post", "/incidents/{id}/ack", "/incidents/2/ack", o, ""},
      {"post", "/incidents/{id}/ack", "/incidents/9/ack", o, ""},
      {"post", "/incidents/{id}/ack", "/incidents/2/ack", "", ""},
      {"put", "/incidents/{id}/notes", "/incidents/1/notes", o, R"({"notes": "two rotors"})"},
      {"put", "/incidents/{id}/notes", "/incidents/1/notes", o, R"({"text": 1})"},
      {"put", "/incidents/{id}/notes", "/incidents/9/notes", o, R"({"notes": ""})"},
      {"put", "/incidents/{id}/notes", "/incidents/1/notes", v, R"({"notes": ""})"},
      {"put", "/incidents/{id}/notes", "/incidents/1/notes", "", R"({"notes": ""})"},
      {"get", "/incidents/{id}/export", "/incidents/1/export", o, ""},
      {"get", "/incidents/{id}/export", "/incidents/9/export", o, ""},
      {"get", "/incidents/{id}/export", "/incidents/1/export", v, ""},
      {"get", "/incidents/{id}/export", "/incidents/1/export", "", ""},
      {"delete", "/incidents/{id}", "/incidents/1", o, ""},
      {"delete", "/incidents/{id}", "/incidents/1", "", ""},
  };
  std::set<std::string> exercised;
  std::set<std::string> statuses_seen;
  for (const auto& call : calls) {
    const std::string what = call.method + " " + call.target + " (token " +
                             (call.token.empty() ? "none" : call.token.substr(0, 6)) + ")";
    const json& op = spec["paths"].at(call.doc_path).at(call.method);
    const auto r = client.Request(http::string_to_verb([&] {
                                    std::string m = call.method;
                                    for (auto& c : m) c = static_cast<char>(std::toupper(c));
                                    return m;
                                  }()),
                                  "/api/v1" + call.target, call.token, call.body);
    const std::string status = std::to_string(r.status);
    ASSERT_TRUE(op["responses"].contains(status))
        << what << ": status " << status << " is not documented; body " << r.body.substr(0, 200);
    exercised.insert(call.method + " " + call.doc_path);
    statuses_seen.insert(call.method + " " + call.doc_path + " " + status);
    const json& response = validator.Resolve(op["responses"][status]);
    if (!response.contains("content")) continue;
    const json& contents = response["content"];
    const std::string media = contents.begin().key();
    const json& content = contents.begin().value();
    EXPECT_EQ(r.content_type.rfind(media, 0), 0u) << what << ": " << r.content_type;
    if (media != "application/json") continue;
    json body;
    ASSERT_NO_THROW(body = json::parse(r.body)) << what << ": " << r.body.substr(0, 200);
    std::vector<std::string> errors;
    validator.Check(content["schema"], body, what, &errors);
    EXPECT_TRUE(errors.empty()) << ::testing::PrintToString(errors);
  }
  {
    // 304: If-None-Match with the image's ETag (HttpClient sends no extra headers).
    const auto first = client.Get("/api/v1/cameras/camx/image", v);
    const std::string etag(first.raw[http::field::etag]);
    ASSERT_FALSE(etag.empty());
    const std::string reply = RawExchange(
        s.port(), "GET /api/v1/cameras/camx/image HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                      v + "\r\nIf-None-Match: " + etag + "\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(StatusOf(reply), 304) << reply;
    if (StatusOf(reply) == 304) statuses_seen.insert("get /cameras/{id}/image 304");
  }
  {
    // Media ranges (HttpClient sends no Range header): 206 with the bytes, 416.
    const auto ranged = [&](const std::string& range) {
      return RawExchange(s.port(),
                         "GET /api/v1/incidents/1/media/1 HTTP/1.1\r\nHost: x\r\n"
                         "Authorization: Bearer " +
                             v + "\r\nRange: " + range + "\r\nConnection: close\r\n\r\n");
    };
    const std::string part = ranged("bytes=10-19");
    EXPECT_EQ(StatusOf(part), 206) << part;
    EXPECT_NE(part.find("Content-Range: bytes 10-19/300"), std::string::npos) << part;
    EXPECT_EQ(part.substr(part.size() - 10), std::string(10, 'j'));
    if (StatusOf(part) == 206) statuses_seen.insert("get /incidents/{id}/media/{media_id} 206");
    const std::string beyond = ranged("bytes=300-");
    EXPECT_EQ(StatusOf(beyond), 416) << beyond;
    EXPECT_NE(beyond.find("Content-Range: bytes */300"), std::string::npos) << beyond;
    if (StatusOf(beyond) == 416) statuses_seen.insert("get /incidents/{id}/media/{media_id} 416");
    // Delete (admin) last: then the incident is gone.
    for (int round = 0; round < 2; ++round) {
      const auto r = client.Request(http::verb::delete_, "/api/v1/incidents/1", a);
      EXPECT_EQ(r.status, round == 0 ? 200 : 404);
      statuses_seen.insert("delete /incidents/{id} " + std::to_string(r.status));
    }
  }
  {
    // GeoJSON from a server whose site has no WGS84 origin: 404.
    TestServer no_origin;
    HttpClient other(no_origin.port());
    const auto r = other.Get("/api/v1/tracks/geojson", no_origin.viewer);
    EXPECT_EQ(r.status, 404);
    statuses_seen.insert("get /tracks/geojson " + std::to_string(r.status));
  }
  {
    // Recovery: arming while guiding (409) and aborting (200) need the phase
    // to move (a frame set), 503 no controller.
    const auto seen = [&](const std::string& op, const HttpResult& r) {
      statuses_seen.insert(op + " " + std::to_string(r.status));
      if (r.status != 200) return;
      std::vector<std::string> errors;
      validator.Check(spec["components"]["schemas"]["RecoveryStatus"], r.Json(), op, &errors);
      EXPECT_TRUE(errors.empty()) << ::testing::PrintToString(errors);
    };
    s.bus.Publish(tracks);
    ASSERT_EQ(recovery.Status().phase, "align");
    const auto busy =
        client.Request(http::verb::post, "/api/v1/recovery/arm", o, R"({"track_id": 1})");
    EXPECT_EQ(busy.status, 409);
    seen("post /recovery/arm", busy);
    const auto aborted = client.Request(http::verb::post, "/api/v1/recovery/abort", a);
    EXPECT_EQ(aborted.Json()["phase"], "abort");
    seen("post /recovery/abort", aborted);
    s.server->api().recovery().SetController(nullptr);
    for (const std::string route : {"arm", "start", "abort"}) {
      const auto r =
          client.Request(http::verb::post, "/api/v1/recovery/" + route, o, R"({"track_id": 1})");
      EXPECT_EQ(r.status, 503) << route;
      seen("post /recovery/" + route, r);
    }
  }
  // Every documented operation was called, and every documented status seen
  // at least once (101 is checked by the stream tests). The wizard's
  // /calibration routes need a lamp flight and a solve to reach their
  // statuses; tests/server/calibration_api_test.cc walks them over a real
  // socket, checks every answer against this document (CheckResponse,
  // tests/server/openapi_spec.h) and that each of them was called.
  ForEachOperation(
      spec, "", [&](const std::string& path, const std::string& method, const json& op) {
        if (path.rfind("/calibration", 0) == 0) return;
        EXPECT_TRUE(exercised.count(method + " " + path)) << method << " " << path;
        for (auto status = op["responses"].begin(); status != op["responses"].end(); ++status) {
          if (status.key() == "101") continue;
          EXPECT_TRUE(statuses_seen.count(method + " " + path + " " + status.key()))
              << "documented but never produced: " << method << " " << path << " " << status.key();
        }
      });
}

TEST(OpenApi, StreamMessagesMatchTheDocument) {
  const json spec = LoadSpec();
  const Validator validator(spec);
  TestServer s;
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  // Publish only once the hub has joined this client (its snapshot holds a
  // health message): candidates are not in the snapshot, and published
  // before the join they were never seen (2 of 9 runs).
  ASSERT_TRUE(ws.ReadType("health", std::chrono::seconds(3)));
  s.bus.Publish(MakeTracks(3, 2));
  events::Alert alert;
  alert.kind = "loiter";
  s.bus.Publish(alert);
  events::CalibrationProgress progress;
  progress.stage = "spots";
  s.bus.Publish(progress);
  events::CandidateUpdate candidates;
  candidates.cameras = {{"cam1", {{1, 2, 3, 4, 0.5, 0, 7}, {5, 6, 0, 0, 0.1, -1, -1}}},
                        {"cam2", {}}};
  s.bus.Publish(candidates);
  events::RecoveryStatus recovery;
  recovery.armed = true;
  recovery.track_id = 4;
  recovery.phase = "descend";
  recovery.has_position = true;
  recovery.heartbeat_age_s = 0.2;
  s.bus.Publish(recovery);
  const std::map<std::string, std::string> schema_of = {
      {"tracks", "Tracks"},           {"alert", "Alert"},           {"health", "Health"},
      {"calibration", "Calibration"}, {"candidates", "Candidates"}, {"recovery", "RecoveryStatus"},
      {"incident", "IncidentMessage"}};  // the alert's incident, created
  std::set<std::string> seen;
  while (seen.size() < schema_of.size()) {
    const auto message = ws.ReadJson(std::chrono::seconds(3));
    ASSERT_TRUE(message) << "saw only " << seen.size() << " types";
    const std::string type = (*message)["type"];
    ASSERT_TRUE(schema_of.count(type)) << type;
    std::vector<std::string> errors;
    validator.Check(spec["components"]["schemas"][schema_of.at(type)], *message, type, &errors);
    EXPECT_TRUE(errors.empty()) << ::testing::PrintToString(errors);
    seen.insert(type);
  }
}

}  // namespace
}  // namespace skywatch::server::testing
