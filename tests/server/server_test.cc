// HTTP API over real sockets: auth, routes, errors, static files, malformed
// input. Every malformed-input case checks that /health still answers after.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "db/sha256.h"
#include "engine/core/error.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

namespace fs = std::filesystem;
using http::verb;

const char* kRig = R"({
  "version": 1,
  "cameras": [
    {"id": "cam1", "model": "kannala_brandt", "width": 1024, "height": 1024,
     "fov_deg": 150,
     "intrinsics": {"fx": 391.2, "fy": 391.0, "cx": 512.3, "cy": 511.8,
                    "k": [0.01, -0.002, 0.0, 0.0]},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}
  ]
})";

TEST(ServerHttp, HealthNeedsNoToken) {
  TestServer s;
  HttpClient client(s.port());
  const auto r = client.Get("/api/v1/health");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/json");
  const auto j = r.Json();
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["cameras"].is_array());
  EXPECT_TRUE(j["fps"].is_number());
  EXPECT_EQ(j["engine"], "none");  // nothing published yet
}

TEST(ServerHttp, HealthReflectsEngineHealth) {
  TestServer s;
  events::HealthUpdate health;
  health.t = 12.0;
  health.fps = 24.5;
  health.cameras = {{"cam1", "ok", 25.0, 3, 0.04}, {"cam2", "stale", 0.0, 100, 7.5}};
  health.stages = {{"detect", 4.2, 9.1}};
  s.bus.Publish(health);
  HttpClient client(s.port());
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/health").Json()["engine"] == "running"; }));
  const auto j = client.Get("/api/v1/health").Json();
  EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 24.5);
  ASSERT_EQ(j["cameras"].size(), 2u);
  EXPECT_EQ(j["cameras"][1]["id"], "cam2");
  EXPECT_EQ(j["cameras"][1]["drops"], 100);
  EXPECT_EQ(j["stages"][0]["stage"], "detect");
}

TEST(ServerHttp, EveryProtectedRouteAnswers401WithoutAValidToken) {
  TestServer s;
  HttpClient client(s.port());
  for (const auto& route : s.server->api().Routes()) {
    if (route.min_role == Role::kNone) continue;
    std::string path = route.path;
    const auto id = path.find("{id}");
    if (id != std::string::npos) path.replace(id, 4, "1");
    const auto method = http::string_to_verb(route.method);
    for (const std::string token : {"", "not-a-token"}) {
      const auto r = client.Request(method, "/api/v1" + path, token, "{}");
      EXPECT_EQ(r.status, 401) << route.method << " " << path << " token '" << token << "'";
      EXPECT_TRUE(r.Json()["error"].is_string());
      EXPECT_EQ(r.raw[http::field::www_authenticate], "Bearer");
    }
  }
  // A malformed Authorization header is no token either.
  const auto raw =
      RawExchange(s.port(), "GET /api/v1/tracks HTTP/1.1\r\nHost: x\r\nAuthorization: Basic " +
                                s.admin + "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(raw), 401);
}

TEST(ServerHttp, RolesAreEnforced) {
  TestServer s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/tracks", s.viewer).status, 200);
  EXPECT_EQ(client.Get("/api/v1/alerts", s.viewer).status, 200);
  EXPECT_EQ(client.Get("/api/v1/metrics", s.viewer).status, 200);
  EXPECT_EQ(client.Request(verb::put, "/api/v1/rig", s.viewer, kRig).status, 403);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/alerts/1/ack", s.viewer).status, 403);
  EXPECT_EQ(client.Request(verb::put, "/api/v1/rig", s.op, kRig).status, 403);
  EXPECT_EQ(client.Get("/api/v1/tokens", s.op).status, 403);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/alerts/1/ack", s.op).status, 404);  // allowed
  EXPECT_EQ(client.Request(verb::put, "/api/v1/rig", s.admin, kRig).status, 200);
  const auto forbidden = client.Request(verb::put, "/api/v1/rig", s.viewer, kRig);
  EXPECT_NE(forbidden.Json()["error"].get<std::string>().find("viewer"), std::string::npos);
}

TEST(ServerHttp, EnvironmentAdminToken) {
  TestServer s({}, std::string("env-secret-123"));
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/tokens", "env-secret-123").status, 200);
  EXPECT_EQ(client.Get("/api/v1/tokens", "env-secret-12").status, 401);
  // Not stored: the store only has the fixture's three tokens.
  EXPECT_EQ(s.store->Tokens().size(), 3u);
  // With the environment token set no token file is created.
  const auto dir = FreshDir("envtoken");
  EXPECT_FALSE(s.server->auth().EnsureAdminToken((dir / "token").string(), 1.0));
  EXPECT_FALSE(fs::exists(dir / "token"));
}

TEST(ServerHttp, FirstStartCreatesAnAdminTokenFile) {
  const auto dir = FreshDir("firststart");
  db::SqliteStoreOptions options;
  auto store = db::OpenSqliteStore(options);
  Auth auth(*store, std::nullopt);
  const auto file = (dir / "admin-token").string();
  ASSERT_EQ(auth.EnsureAdminToken(file, 1.0).value_or(""), file);
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  std::string token;
  std::ifstream(file) >> token;
  EXPECT_EQ(token.size(), 64u);
  const auto who = auth.Authenticate(token);
  ASSERT_TRUE(who);
  EXPECT_EQ(who->role, Role::kAdmin);
  // Only the hash is stored.
  ASSERT_TRUE(store->FindToken(db::Sha256Hex(token)));
  EXPECT_FALSE(store->FindToken(token));
  // Second start: an admin exists, nothing new is created.
  EXPECT_FALSE(auth.EnsureAdminToken((dir / "again").string(), 2.0));
  EXPECT_FALSE(fs::exists(dir / "again"));
}

TEST(ServerHttp, TokensCreateUseRevoke) {
  TestServer s;
  HttpClient client(s.port());
  const auto created = client.Request(verb::post, "/api/v1/tokens", s.admin,
                                      R"({"role": "operator", "label": "c2 link"})");
  ASSERT_EQ(created.status, 201) << created.body;
  const auto j = created.Json();
  const std::string token = j["token"];
  EXPECT_EQ(j["role"], "operator");
  EXPECT_EQ(client.Get("/api/v1/tracks", token).status, 200);
  EXPECT_EQ(client.Request(verb::put, "/api/v1/rig", token, kRig).status, 403);
  const auto list = client.Get("/api/v1/tokens", s.admin).Json();
  EXPECT_EQ(list.size(), 4u);
  for (const auto& t : list) EXPECT_FALSE(t.contains("token")) << "secrets are never listed";
  const auto id = std::to_string(j["id"].get<int>());
  EXPECT_EQ(client.Request(verb::delete_, "/api/v1/tokens/" + id, s.admin).status, 200);
  EXPECT_EQ(client.Get("/api/v1/tracks", token).status, 401);
  EXPECT_EQ(client.Request(verb::delete_, "/api/v1/tokens/" + id, s.admin).status, 404);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/tokens", s.admin, R"({"role": "root"})").status,
            400);
  EXPECT_EQ(client
                .Request(verb::post, "/api/v1/tokens", s.admin, R"({"role": "viewer",
            "extra": 1})")
                .status,
            400);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/tokens", s.admin, "{not json").status, 400);
  // The audit log names who did it.
  const auto audit = client.Get("/api/v1/audit", s.admin).Json();
  ASSERT_GE(audit.size(), 2u);
  EXPECT_EQ(audit[0]["action"], "token.revoke");
  EXPECT_NE(audit[0]["actor"].get<std::string>().find("test admin"), std::string::npos);
}

TEST(ServerHttp, LiveTracksAndHistory) {
  TestServer s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/tracks", s.viewer).Json(), nlohmann::json::array());
  for (int frame = 1; frame <= 50; ++frame) s.bus.Publish(MakeTracks(frame, 3));
  ASSERT_TRUE(WaitFor([&] {
    const auto j = client.Get("/api/v1/tracks", s.viewer).Json();
    return j.size() == 3 && j[0]["t"].get<double>() == 50 * 0.04;
  }));
  const auto live = client.Get("/api/v1/tracks", s.viewer).Json();
  EXPECT_EQ(live[2]["id"], 3);
  EXPECT_EQ(live[2]["position"], (nlohmann::json{70.0, 5.0, 52.0}));
  EXPECT_EQ(live[2]["covariance"].size(), 9u);
  EXPECT_EQ(live[2]["state"], "confirmed");
  EXPECT_EQ(live[0]["class"], "drone");
  EXPECT_DOUBLE_EQ(live[0]["class_score"].get<double>(), 0.6);
  EXPECT_EQ(live[2]["class"], "aircraft");
  EXPECT_DOUBLE_EQ(live[2]["class_score"].get<double>(), 0.8);
  s.store->Flush();
  // Every frame went to the store, even those the live view coalesced.
  const auto all = client.Get("/api/v1/tracks/history?from=0&to=10", s.viewer).Json();
  EXPECT_EQ(all.size(), 150u);
  const auto one = client.Get("/api/v1/tracks/history?from=0.4&to=0.8&id=2", s.viewer).Json();
  ASSERT_EQ(one.size(), 11u);  // frames 10..20
  for (const auto& p : one) {
    EXPECT_EQ(p["id"], 2);
    EXPECT_EQ(p["class"], "bird");  // stored with the point
    EXPECT_DOUBLE_EQ(p["class_score"].get<double>(), 0.7);
  }
  EXPECT_EQ(client.Get("/api/v1/tracks/history?from=0&to=10&limit=5", s.viewer).Json().size(), 5u);
  for (const std::string bad :
       {"", "?from=1", "?to=1", "?from=x&to=1", "?from=2&to=1", "?from=0&to=1&id=abc",
        "?from=0&to=1&id=-1", "?from=%zz&to=1", "?from=nan&to=1", "?from=0&to=1&limit=0"}) {
    const auto r = client.Get("/api/v1/tracks/history" + bad, s.viewer);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_TRUE(r.Json()["error"].is_string()) << bad;
  }
}

TEST(ServerHttp, AlertsAreStoredAndAcknowledged) {
  TestServer s;
  HttpClient client(s.port());
  events::Alert alert;
  alert.t = 3.5;
  alert.kind = "zone_entry";
  alert.track_id = 7;
  alert.zone = "runway";
  alert.message = "track 7 entered runway";
  s.bus.Publish(alert);
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/alerts", s.viewer).Json().size() == 1; }));
  const auto listed = client.Get("/api/v1/alerts", s.viewer).Json()[0];
  EXPECT_EQ(listed["kind"], "zone_entry");
  EXPECT_EQ(listed["track_id"], 7);
  EXPECT_EQ(listed["acknowledged"], false);
  const std::string id = std::to_string(listed["id"].get<int>());
  const auto ack = client.Request(verb::post, "/api/v1/alerts/" + id + "/ack", s.op);
  ASSERT_EQ(ack.status, 200) << ack.body;
  EXPECT_EQ(ack.Json()["acknowledged"], true);
  EXPECT_NE(ack.Json()["acknowledged_by"].get<std::string>().find("test operator"),
            std::string::npos);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/alerts/" + id + "/ack", s.op).status, 409);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/alerts/999/ack", s.op).status, 404);
  EXPECT_EQ(client.Request(verb::post, "/api/v1/alerts/abc/ack", s.op).status, 404);
  EXPECT_EQ(client.Get("/api/v1/alerts", s.viewer).Json()[0]["acknowledged"], true);
  EXPECT_EQ(s.store->AuditLog(1).at(0).action, "alert.ack");
}

TEST(ServerHttp, RigVersions) {
  TestServer s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/rig", s.viewer).status, 404);
  const auto bad = client.Request(verb::put, "/api/v1/rig", s.admin, R"({"version": 1})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.Json()["error"].get<std::string>().find("PUT /rig"), std::string::npos) << bad.body;
  const auto bad_json = client.Request(verb::put, "/api/v1/rig", s.admin, "{\"cameras\": [");
  EXPECT_EQ(bad_json.status, 400);
  const auto put = client.Request(verb::put, "/api/v1/rig", s.admin, kRig);
  ASSERT_EQ(put.status, 200) << put.body;
  EXPECT_EQ(put.Json()["cameras"], 1);
  const auto get = client.Get("/api/v1/rig", s.viewer);
  ASSERT_EQ(get.status, 200);
  EXPECT_EQ(get.body, kRig);
  EXPECT_EQ(client.Request(verb::put, "/api/v1/rig", s.admin, kRig).status, 200);
  const auto versions = client.Get("/api/v1/rig/versions", s.viewer).Json();
  ASSERT_EQ(versions.size(), 2u);
  EXPECT_FALSE(versions[0]["active"].get<bool>());
  EXPECT_TRUE(versions[1]["active"].get<bool>());
  EXPECT_NE(versions[1]["changed_by"].get<std::string>().find("test admin"), std::string::npos);
}

TEST(ServerHttp, MetricsArePrometheusText) {
  TestServer s;
  HttpClient client(s.port());
  s.bus.Publish(MakeTracks(1, 4));
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/tracks", s.viewer).Json().size() == 4; }));
  const auto r = client.Get("/api/v1/metrics", s.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type.rfind("text/plain; version=0.0.4", 0), 0u);
  const std::regex sample(
      R"(^[a-zA-Z_:][a-zA-Z0-9_:]*(\{([a-zA-Z_]+="[^"]*",?)*\})? -?[0-9.e+-]+$)");
  const std::regex meta(R"(^# (HELP|TYPE) [a-zA-Z_:][a-zA-Z0-9_:]* .+$)");
  std::istringstream lines(r.body);
  int samples = 0;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_TRUE(std::regex_match(line, sample) || std::regex_match(line, meta)) << line;
    samples += line[0] != '#';
  }
  EXPECT_GE(samples, 20);
  EXPECT_NE(r.body.find("\nskywatch_tracks 4\n"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("skywatch_track_updates_total 1\n"), std::string::npos);
}

// A scaled-out site's engine health (docs/scale-out.md): its edge nodes and
// the split's added latency in /health and /metrics; a site without nodes
// has neither.
TEST(ServerHttp, ScaledOutSiteNodesAndSplitLatencyInHealthAndMetrics) {
  TestServer s;
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/metrics", s.viewer).body.find("skywatch_node_up"),
            std::string::npos);
  events::HealthUpdate health;
  health.cameras = {{"cam1", "ok", 15, 0, 0.01}, {"cam2", "lost", 0, 0, 3.0}};
  health.nodes = {{"e1", "online", 0.25, 1200, 3, {"cam1"}},
                  {"e2", "lost", -0.5, 600, 0, {"cam2"}}};
  health.split_latency = events::SplitLatency{900, 0.75, 4.5, 9.25};
  s.bus.Publish(health);
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/health").Json().contains("nodes"); }));
  const auto h = client.Get("/api/v1/health").Json();
  ASSERT_EQ(h["nodes"].size(), 2u);
  EXPECT_EQ(h["nodes"][1]["state"], "lost");
  EXPECT_EQ(h["nodes"][0]["rejected"], 3);
  EXPECT_EQ(h["split_latency"]["sets"], 900);
  EXPECT_EQ(h["split_latency"]["p50_ms"], 0.75);
  EXPECT_EQ(h["split_latency"]["p99_ms"], 4.5);
  EXPECT_EQ(h["split_latency"]["max_ms"], 9.25);
  const std::string m = client.Get("/api/v1/metrics", s.viewer).body;
  for (const char* line :
       {"\nskywatch_node_up{node=\"e1\"} 1\n", "\nskywatch_node_up{node=\"e2\"} 0\n",
        "\nskywatch_node_messages_total{node=\"e2\"} 600\n",
        "\nskywatch_node_rejected_total{node=\"e1\"} 3\n",
        "\nskywatch_node_clock_offset_ms{node=\"e2\"} -0.5\n",
        "\nskywatch_split_latency_ms{stat=\"p50\"} 0.75\n",
        "\nskywatch_split_latency_ms{stat=\"p99\"} 4.5\n",
        "\nskywatch_split_latency_ms{stat=\"max\"} 9.25\n",
        "\nskywatch_split_latency_sets_total 900\n"})
    EXPECT_NE(m.find(line), std::string::npos) << line << m;
}

TEST(ServerHttp, UnknownRoutesAndMethods) {
  TestServer s;
  HttpClient client(s.port());
  auto r = client.Get("/api/v1/nope", s.viewer);
  EXPECT_EQ(r.status, 404);
  EXPECT_TRUE(r.Json()["error"].is_string());
  r = client.Request(verb::delete_, "/api/v1/tracks", s.admin);
  EXPECT_EQ(r.status, 405);
  r = client.Get("/api/v1/stream", s.viewer);  // not an upgrade
  EXPECT_EQ(r.status, 426);
  r = client.Get("/api/v2/health");
  EXPECT_EQ(r.status, 404);  // a static path; no console configured
}

class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("web");
    fs::create_directories(dir_ / "web" / "assets");
    std::ofstream(dir_ / "web" / "index.html") << "<!doctype html><title>Skywatch</title>";
    std::ofstream(dir_ / "web" / "assets" / "app.js") << "console.log(1)";
    std::ofstream(dir_ / "web" / "assets" / "style.CSS") << "body{}";
    std::ofstream(dir_ / "secret.txt") << "TOPSECRET";
    fs::create_symlink(dir_ / "secret.txt", dir_ / "web" / "link.txt");
    ServerOptions options;
    options.web_root = (dir_ / "web").string();
    server_ = std::make_unique<TestServer>(options);
  }
  fs::path dir_;
  std::unique_ptr<TestServer> server_;
};

TEST_F(StaticFilesTest, ServesFilesWithContentTypesAndNoToken) {
  HttpClient client(server_->port());
  auto r = client.Get("/");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(r.body, "<!doctype html><title>Skywatch</title>");
  r = client.Get("/assets/app.js");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(client.Get("/assets/style.CSS").content_type, "text/css; charset=utf-8");
  EXPECT_EQ(client.Get("/assets/").status, 404);  // a folder without index.html
  EXPECT_EQ(client.Get("/missing.js").status, 404);
  EXPECT_EQ(client.Request(verb::post, "/index.html").status, 405);
  const auto head = client.Request(verb::head, "/index.html");
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
}

TEST_F(StaticFilesTest, RejectsTraversal) {
  HttpClient client(server_->port());
  for (const std::string target :
       {"/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2fsecret.txt",
        "/assets/..%2F..%2Fsecret.txt", "/..", "/a\\..\\secret.txt", "/%00index.html", "/%zz"}) {
    const auto raw = RawExchange(server_->port(), "GET " + target +
                                                      " HTTP/1.1\r\nHost: x\r\nConnection: "
                                                      "close\r\n\r\n");
    EXPECT_EQ(StatusOf(raw), 400) << target << "\n" << raw;
    EXPECT_EQ(raw.find("TOPSECRET"), std::string::npos) << target;
  }
  const auto link = client.Get("/link.txt");  // a symlink out of the root
  EXPECT_EQ(link.status, 403);
  EXPECT_EQ(link.body.find("TOPSECRET"), std::string::npos);
  EXPECT_TRUE(server_->Healthy());
}

TEST(ServerMalformed, GarbageNeverTakesTheServerDown) {
  ServerOptions options;
  options.body_limit = 4096;
  options.header_limit = 2048;
  TestServer s(options);
  struct Case {
    std::string name, bytes;
    int status;  // 0: the server may just close
  };
  const std::vector<Case> cases = {
      {"garbage", "GARBAGE\r\n\r\n", 400},
      {"binary", std::string("\x00\xff\x16\x03\x01\x02\x00\x01", 8) + "\r\n\r\n", 400},
      {"tls hello", std::string("\x16\x03\x01\x00\xa5\x01\x00\x00\xa1\x03\x03", 11), 400},
      {"bad version", "GET /api/v1/health HTTP/9.9\r\n\r\n", 400},
      {"no target", "GET  HTTP/1.1\r\nHost: x\r\n\r\n", 400},
      {"relative target", "GET api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n", 400},
      {"huge content-length",
       "PUT /api/v1/rig HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000000\r\n\r\n{", 413},
      {"huge header",
       "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-Junk: " + std::string(4000, 'a') + "\r\n\r\n",
       431},
      {"bad chunk",
       "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
       "zz\r\nabc\r\n0\r\n\r\n",
       400},
      {"huge chunked body",
       "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
       "100000\r\n" +
           std::string(5000, 'a'),
       413},
      {"bad content-length",
       "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n", 400},
      {"truncated", "GET /api/v1/hea", 0},
      {"empty", "", 0},
      {"bad JSON with a valid token",
       "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + s.admin +
           "\r\nContent-Length: 9\r\nConnection: close\r\n\r\n{\"role\":[",
       400},
      {"JSON of the wrong shape",
       "POST /api/v1/tokens HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + s.admin +
           "\r\nContent-Length: 9\r\nConnection: close\r\n\r\n[1,2,3]  ",
       400},
      {"deep JSON",
       "PUT /api/v1/rig HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + s.admin +
           "\r\nContent-Length: 4000\r\nConnection: close\r\n\r\n" + std::string(4000, '['),
       400},
      {"websocket upgrade elsewhere",
       "GET /api/v1/tracks HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
       404},
      {"websocket without token",
       "GET /api/v1/stream HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n",
       401},
      {"websocket bad version",
       "GET /api/v1/stream?access_token=" + s.viewer +
           " HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 7\r\n\r\n",
       426},
  };
  for (const auto& c : cases) {
    const auto raw = RawExchange(s.port(), c.bytes);
    if (c.status != 0) {
      EXPECT_EQ(StatusOf(raw), c.status) << c.name << ":\n" << raw.substr(0, 300);
      if (StatusOf(raw) >= 400 && c.status != 426) {
        const auto body = raw.substr(raw.find("\r\n\r\n") + 4);
        EXPECT_NO_THROW((void)nlohmann::json::parse(body).at("error")) << c.name << ": " << body;
      }
    }
    ASSERT_TRUE(s.Healthy()) << "server down after: " << c.name;
  }
  EXPECT_GE(s.server->metrics().http_malformed.load(), 8);
}

TEST(ServerMalformed, IdleAndSlowlorisConnectionsTimeOut) {
  ServerOptions options;
  options.read_timeout_s = 0.3;
  TestServer s(options);
  const auto start = std::chrono::steady_clock::now();
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), s.port()));
  net::write(socket, net::buffer(std::string("GET /api/v1/health HTTP/1.1\r\nHost: x\r\n")));
  char c;
  beast::error_code ec;
  socket.read_some(net::buffer(&c, 1), ec);  // blocks until the server gives up
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(ec) << "the server answered a half request";
  EXPECT_LT(waited, 5.0);
  EXPECT_TRUE(s.Healthy());
}

TEST(ServerHttp, ManyClientsInParallel) {
  TestServer s;
  std::atomic<int> ok{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&] {
      HttpClient client(s.port());
      for (int i = 0; i < 100; ++i) ok += client.Get("/api/v1/tracks", s.viewer).status == 200;
    });
  }
  for (auto& c : clients) c.join();
  EXPECT_EQ(ok.load(), 800);
}

TEST(ServerHttp, ParseListenAddress) {
  ServerOptions o;
  ParseListenAddress("0.0.0.0:9000", "--listen", &o);
  EXPECT_EQ(o.address, "0.0.0.0");
  EXPECT_EQ(o.port, 9000);
  ParseListenAddress("[::1]:80", "--listen", &o);
  EXPECT_EQ(o.address, "::1");
  for (const std::string bad :
       {"8080", "localhost:80", "1.2.3.4:", ":80", "1.2.3.4:99999", "1.2.3.4:8a"}) {
    EXPECT_THROW(ParseListenAddress(bad, "--listen", &o), InputError) << bad;
  }
}

TEST(ServerHttp, AddressInUseIsInputError) {
  TestServer s;
  ServerOptions options;
  options.address = "127.0.0.1";
  options.port = s.port();
  Server second(options, *s.store, s.bus, std::nullopt);
  EXPECT_THROW(second.Start(), InputError);
}

}  // namespace
}  // namespace skywatch::server::testing
