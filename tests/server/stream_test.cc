// GET /api/v1/stream over real sockets: snapshot, updates, auth, bad frames,
// and the slow-client policy.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using namespace std::chrono_literals;

TEST(ServerStream, SnapshotOnConnectThenUpdates) {
  TestServer s;
  s.bus.Publish(MakeTracks(7, 2));
  events::Alert alert;
  alert.kind = "loiter";
  alert.track_id = 2;
  alert.zone = "tower";
  s.bus.Publish(alert);
  events::CalibrationProgress progress;
  progress.stage = "bundle_adjustment";
  progress.progress = 0.25;
  s.bus.Publish(progress);
  HttpClient http(s.port());
  ASSERT_TRUE(WaitFor([&] { return http.Get("/api/v1/alerts", s.viewer).Json().size() == 1; }));

  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  std::map<std::string, nlohmann::json> snapshot;
  while (snapshot.size() < 4) {
    auto message = ws.ReadJson(3s);
    ASSERT_TRUE(message) << "snapshot incomplete: " << snapshot.size();
    snapshot[(*message)["type"]] = *message;
  }
  EXPECT_EQ(snapshot["tracks"]["frame"], 7);
  EXPECT_EQ(snapshot["tracks"]["tracks"].size(), 2u);
  EXPECT_EQ(snapshot["tracks"]["tracks"][1]["id"], 2);
  EXPECT_EQ(snapshot["tracks"]["tracks"][1]["class"], "bird");
  EXPECT_DOUBLE_EQ(snapshot["tracks"]["tracks"][1]["class_score"].get<double>(), 0.7);
  EXPECT_EQ(snapshot["alert"]["zone"], "tower");
  EXPECT_EQ(snapshot["alert"]["acknowledged"], false);
  EXPECT_EQ(snapshot["health"]["status"], "ok");
  EXPECT_DOUBLE_EQ(snapshot["calibration"]["progress"].get<double>(), 0.25);

  // Updates arrive in order; the last one is the newest frame.
  for (int frame = 8; frame <= 20; ++frame) s.bus.Publish(MakeTracks(frame, 3));
  int last_frame = 0;
  std::int64_t last_seq = snapshot["tracks"]["seq"];
  while (last_frame < 20) {
    auto message = ws.ReadType("tracks", 3s);
    ASSERT_TRUE(message);
    EXPECT_GT((*message)["seq"].get<std::int64_t>(), last_seq);
    last_seq = (*message)["seq"];
    last_frame = (*message)["frame"];
  }
  EXPECT_EQ(last_frame, 20);

  // Acknowledging streams the changed alert.
  const auto id = http.Get("/api/v1/alerts", s.viewer).Json()[0]["id"].get<int>();
  ASSERT_EQ(
      http.Request(http::verb::post, "/api/v1/alerts/" + std::to_string(id) + "/ack", s.op).status,
      200);
  const auto acked = ws.ReadType("alert", 3s);
  ASSERT_TRUE(acked);
  EXPECT_EQ((*acked)["acknowledged"], true);
  // Health is pushed periodically (health_interval_s = 1).
  EXPECT_TRUE(ws.ReadType("health", 3s));
}

TEST(ServerStream, NeedsAViewerToken) {
  TestServer s;
  EXPECT_THROW(WsClient(s.port(), "/api/v1/stream", ""), beast::system_error);
  EXPECT_THROW(WsClient(s.port(), "/api/v1/stream", "wrong"), beast::system_error);
  EXPECT_THROW(WsClient(s.port(), "/api/v1/stream?access_token=wrong", ""), beast::system_error);
  WsClient by_query(s.port(), "/api/v1/stream?access_token=" + s.viewer, "");
  EXPECT_TRUE(by_query.ReadType("health", 3s));
  WsClient by_header(s.port(), "/api/v1/stream", s.admin);
  EXPECT_TRUE(by_header.ReadType("health", 3s));
  EXPECT_TRUE(s.Healthy());
}

// Opens a WebSocket by hand (raw TCP) so that arbitrary bytes can follow.
std::unique_ptr<tcp::socket> RawWebSocket(net::io_context& ioc, unsigned short port,
                                          const std::string& token) {
  auto socket = std::make_unique<tcp::socket>(ioc);
  socket->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  const std::string request = "GET /api/v1/stream?access_token=" + token +
                              " HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: "
                              "Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                              "Sec-WebSocket-Version: 13\r\n\r\n";
  net::write(*socket, net::buffer(request));
  std::string response;
  char c;
  while (response.find("\r\n\r\n") == std::string::npos) {
    net::read(*socket, net::buffer(&c, 1));
    response += c;
  }
  EXPECT_EQ(StatusOf(response), 101) << response;
  return socket;
}

// Reads until the server closes the connection; false if it stays open.
bool ServerCloses(tcp::socket& socket, std::chrono::milliseconds timeout) {
  socket.non_blocking(true);
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buffer[65536];
  while (std::chrono::steady_clock::now() < end) {
    beast::error_code ec;
    socket.read_some(net::buffer(buffer), ec);
    if (ec == net::error::would_block) {
      std::this_thread::sleep_for(5ms);
      continue;
    }
    if (ec) return true;  // eof or reset
  }
  return false;
}

std::string Masked(std::uint8_t first, const std::string& payload) {
  std::string frame;
  frame.push_back(static_cast<char>(first));
  if (payload.size() < 126) {
    frame.push_back(static_cast<char>(0x80 | payload.size()));
  } else {
    frame.push_back(static_cast<char>(0x80 | 126));
    frame.push_back(static_cast<char>(payload.size() >> 8));
    frame.push_back(static_cast<char>(payload.size() & 0xff));
  }
  const char key[4] = {0x11, 0x22, 0x33, 0x44};
  frame.append(key, 4);
  for (std::size_t i = 0; i < payload.size(); ++i) frame.push_back(payload[i] ^ key[i % 4]);
  return frame;
}

TEST(ServerStream, BadFramesCloseOnlyThatClient) {
  TestServer s;
  WsClient good(s.port(), "/api/v1/stream", s.viewer);
  std::string huge_header("\x82\xff\x00\x00\x01\x00\x00\x00\x00\x00\x11\x22\x33\x44", 14);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unmasked", std::string("\x81\x05hello", 7)},
      {"reserved opcode", Masked(0x83, "abc")},
      {"rsv bits", Masked(0xC1, "abc")},
      {"invalid utf-8", Masked(0x81, "\xff\xfe\xfd")},
      {"control frame too long", Masked(0x89, std::string(200, 'p'))},
      {"fragmented control", Masked(0x09, "ping")},
      {"message over the limit", huge_header},
      {"continuation without start", Masked(0x80, "abc")},
      {"garbage", std::string("\xde\xad\xbe\xef\xde\xad\xbe\xef", 8)},
  };
  for (const auto& [name, bytes] : cases) {
    net::io_context ioc;
    auto socket = RawWebSocket(ioc, s.port(), s.viewer);
    net::write(*socket, net::buffer(bytes));
    EXPECT_TRUE(ServerCloses(*socket, 3000ms)) << name;
    ASSERT_TRUE(s.Healthy()) << "server down after: " << name;
  }
  // A well-behaved client on the same server was not affected.
  s.bus.Publish(MakeTracks(99, 1));
  const auto tracks = good.ReadType("tracks", 3s);
  ASSERT_TRUE(tracks);
  EXPECT_EQ((*tracks)["frame"], 99);
  EXPECT_GE(s.server->metrics().ws_bad_frames.load(), 8);
}

TEST(ServerStream, SlowClientGetsLatestOnlyAndIsClosedFastClientKeepsUp) {
  ServerOptions options;
  options.ws_send_buffer_bytes = 4096;  // so that a client that does not read stalls quickly
  options.ws_max_dropped = 100;
  TestServer s(options);

  WsClient slow(s.port(), "/api/v1/stream", s.viewer, /*receive_buffer_bytes=*/4096);
  std::atomic<int> fast_frames{0};
  std::atomic<int> fast_last{-1};
  std::atomic<bool> fast_closed{false};
  std::thread fast_reader([&] {
    WsClient fast(s.port(), "/api/v1/stream", s.viewer);
    fast_last = 0;
    for (;;) {
      auto message = fast.ReadJson(5s);
      if (!message) {
        fast_closed = true;
        return;
      }
      if ((*message)["type"] != "tracks") continue;
      ++fast_frames;
      fast_last = (*message)["frame"].get<int>();
      if (fast_last == 100000) return;
    }
  });
  ASSERT_TRUE(WaitFor([&] { return fast_last >= 0 && s.server->metrics().ws_clients == 2; }));

  // ~12 kB frames every 2 ms until the slow client has been closed.
  double max_publish_ms = 0;
  int published = 0;
  for (int frame = 1; frame <= 3000 && s.server->metrics().ws_closed_slow == 0; ++frame) {
    const auto update = MakeTracks(frame, 50);
    const auto t0 = std::chrono::steady_clock::now();
    s.bus.Publish(update);
    max_publish_ms = std::max(
        max_publish_ms,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ++published;
    std::this_thread::sleep_for(2ms);
  }
  s.bus.Publish(MakeTracks(100000, 1));
  fast_reader.join();
  std::cout << "slow-client test: published " << published << " frames, fast client got "
            << fast_frames << ", max Publish() " << max_publish_ms << " ms, replaced "
            << s.server->metrics().ws_tracks_replaced << "\n";

  EXPECT_EQ(s.server->metrics().ws_closed_slow.load(), 1) << "the slow client is closed";
  EXPECT_FALSE(fast_closed) << "the fast client must not be closed";
  EXPECT_EQ(fast_last.load(), 100000) << "the fast client got the newest frame";
  EXPECT_GT(s.server->metrics().ws_tracks_replaced.load(), 0);
  // The slow client, draining what reached it, sees gaps (latest only), then
  // the end of the connection.
  int slow_frames = 0;
  int previous = 0;
  int gaps = 0;
  while (auto message = slow.ReadJson(2s)) {
    if ((*message)["type"] != "tracks") continue;
    ++slow_frames;
    const int frame = (*message)["frame"];
    gaps += frame > previous + 1 && previous > 0;
    previous = frame;
  }
  std::cout << "slow client drained " << slow_frames << " frames (" << gaps << " gaps)\n";
  EXPECT_LT(slow_frames, published);
  EXPECT_TRUE(s.Healthy());
  EXPECT_EQ(s.server->metrics().ws_clients.load(), 0);
}

}  // namespace
}  // namespace skywatch::server::testing
