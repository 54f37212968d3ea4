// Issue 20's crash class: invalid UTF-8 anywhere a client can put bytes
// (JSON bodies of every route, paths, queries, WebSocket messages) is a 4xx
// whose body is valid JSON, never a 5xx and never a dead server. Before the
// fix one PUT /rig with "\xff" inside a JSON string terminated serve (the
// parse error's message echoed the byte and its dump threw type_error.316).
#include <gtest/gtest.h>

#include <regex>

#include "engine/io/json_text.h"
#include "server/app/demo_calibration.h"
#include "server/wizard/calibration_session.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using http::verb;

// Every answer to hostile input: a client error with a JSON body that is
// valid UTF-8, and a server that still answers.
void ExpectCleanRefusal(TestServer& s, const HttpResult& r, const std::string& what) {
  EXPECT_GE(r.status, 400) << what;
  EXPECT_LT(r.status, 500) << what << ": " << r.body;
  EXPECT_TRUE(IsValidUtf8(r.body)) << what;
  EXPECT_NO_THROW((void)nlohmann::json::parse(r.body).at("error")) << what << ": " << r.body;
  ASSERT_TRUE(s.Healthy()) << "server down after: " << what;
}

TEST(InvalidUtf8, InABodyOfEveryRouteIsA4xx) {
  TestServer s;
  // The wizard mounted, so that its routes parse their bodies (without one
  // they answer 503 before reading them).
  CalibrationSession wizard(DemoCalibrationSite(), s.bus, {});
  s.calibration->SetSession(&wizard);
  HttpClient client(s.port());
  const std::vector<std::string> bodies = {
      "{\"name\": \"x\xff\"}",             // inside a string
      "{\"\xfe\": 1}",                     // in a key
      "{\"zone\": \"\xed\xa0\x80\"}",      // an encoded UTF-16 surrogate
      "{\"id\": \"\xc0\xaf\"}",            // an overlong '/'
      std::string("\xff\xfe\x00\x01", 4),  // not JSON at all
  };
  int body_routes = 0;
  for (const auto& route : s.server->api().Routes()) {
    if (route.path == "/stream") continue;  // a WebSocket upgrade
    const std::string target =
        "/api/v1" + std::regex_replace(route.path, std::regex("\\{id\\}"), "1");
    const auto method = http::string_to_verb(route.method);
    // A route that parses its body says so about a truncated one.
    bool reads_body = false;
    if (method != verb::get) {
      const auto truncated = client.Request(method, target, s.admin, "{");
      reads_body =
          truncated.status == 400 && truncated.body.find("invalid JSON") != std::string::npos;
    }
    body_routes += reads_body;
    for (const auto& body : bodies) {
      const std::string what =
          route.method + " " + target + " with " + std::to_string(body.size()) + " hostile bytes";
      const auto r = client.Request(method, target, s.admin, body);
      if (reads_body) {
        EXPECT_EQ(r.status, 400) << what << ": " << r.body;
        if (body.front() == '{') {
          EXPECT_NE(r.body.find("not valid UTF-8"), std::string::npos) << what;
        }
        ExpectCleanRefusal(s, r, what);
      } else {
        // Ignored; 503 is this test server's documented "no vehicle to recover".
        EXPECT_TRUE(r.status < 500 ||
                    (r.status == 503 && target.find("/recovery/") != std::string::npos))
            << what << ": " << r.status << " " << r.body;
        EXPECT_TRUE(IsValidUtf8(r.body)) << what;
        ASSERT_TRUE(s.Healthy()) << "server down after: " << what;
      }
    }
  }
  // PUT /rig, POST /tokens, POST /zones, PUT /zones/{id}, POST /recovery/arm,
  // the wizard's cameras, baselines, intrinsics and boards at least.
  EXPECT_GE(body_routes, 8);
}

TEST(InvalidUtf8, TheRoutesThatCrashedSayWhatIsWrong) {
  TestServer s;
  HttpClient client(s.port());
  const std::string body = "{\"role\": \"viewer\", \"name\": \"bad \xff byte\"}";
  for (const auto& [method, target] :
       std::vector<std::pair<verb, std::string>>{{verb::put, "/api/v1/rig"},
                                                 {verb::post, "/api/v1/tokens"},
                                                 {verb::put, "/api/v1/zones/z1"},
                                                 {verb::post, "/api/v1/zones"}}) {
    const auto r = client.Request(method, target, s.admin, body);
    EXPECT_EQ(r.status, 400) << target;
    const std::string error = r.Json()["error"];
    EXPECT_NE(error.find(": not valid UTF-8 (byte 32)"), std::string::npos)
        << target << ": " << error;
  }
  ASSERT_TRUE(s.Healthy());
}

TEST(InvalidUtf8, InAPathOrAQueryIsA400) {
  TestServer s;
  HttpClient client(s.port());
  for (const std::string target : {"/api/v1/zones/%FF", "/api/v1/no%C0%AFroute", "/index%FF.html",
                                   "/%ED%A0%80", "/api/v1/tracks/history?from=0&to=1&camera=%FF",
                                   "/api/v1/tracks/history?%FE=1", "/api/v1/alerts?since=%C3"}) {
    const auto r = client.Get(target, s.admin);
    EXPECT_EQ(r.status, 400) << target << ": " << r.body;
    EXPECT_NE(r.body.find("not valid UTF-8"), std::string::npos) << target << ": " << r.body;
    ExpectCleanRefusal(s, r, target);
  }
  // Raw (not percent-encoded) bytes in the request line.
  const auto raw = RawExchange(s.port(),
                               "GET /api/v1/zones/\xff\xfe HTTP/1.1\r\nHost: x\r\n"
                               "Authorization: Bearer " +
                                   s.admin + "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(StatusOf(raw), 400) << raw.substr(0, 200);
  ASSERT_TRUE(s.Healthy());
}

TEST(InvalidUtf8, InAWebSocketMessageDoesNotHurtTheServer) {
  TestServer s;
  {
    WsClient ws(s.port(), "/api/v1/stream?access_token=" + s.viewer, "");
    ws.ws().binary(false);
    beast::error_code ec;
    ws.ws().write(net::buffer(std::string("{\"subscribe\": \"\xff\"}")), ec);  // invalid text frame
  }
  ASSERT_TRUE(s.Healthy());
  s.bus.Publish(MakeTracks(1, 2));
  WsClient ws(s.port(), "/api/v1/stream?access_token=" + s.viewer, "");
  s.bus.Publish(MakeTracks(2, 2));
  EXPECT_TRUE(ws.ReadType("tracks", std::chrono::milliseconds(3000)).has_value());
}

}  // namespace
}  // namespace skywatch::server::testing
