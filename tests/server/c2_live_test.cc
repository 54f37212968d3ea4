// The live C2 outputs of `skywatch serve` (docs/c2.md "Live outputs"): the
// demo site feeds a CoT UDP listener, an ASTERIX UDP listener and a TCP TAK
// stand-in, all started by the test on 127.0.0.1. The TCP receiver is closed
// and restarted: serve reconnects, only the outage's messages are lost, the
// engine's frame rate holds, and /health says so.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "tests/server/serve_process.h"
#include "tests/server/test_client.h"

namespace skywatch::server {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// CLOEXEC: serve, forked later, must not inherit (and keep open) our sockets.
int Bound(int type, int port = 0) {
  const int fd = ::socket(AF_INET, type | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  if (type == SOCK_STREAM) ::listen(fd, 4);
  return fd;
}

int PortOf(int fd) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

// Calls on_bytes with each receive on `fd` for `ms` (a datagram, or a piece
// of a stream); stops early when the peer closes or on_bytes says so.
template <typename OnBytes>
void ReceiveFor(int fd, int ms, OnBytes on_bytes) {
  const auto end = Clock::now() + std::chrono::milliseconds(ms);
  char buf[65536];
  while (Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return;
    on_bytes(std::string_view(buf, static_cast<std::size_t>(n)));
  }
}

// Datagrams received within `ms`.
std::vector<std::string> Datagrams(int fd, int ms) {
  std::vector<std::string> out;
  ReceiveFor(fd, ms, [&](std::string_view d) { out.emplace_back(d); });
  return out;
}

int Accept(int listener, int ms) {
  pollfd p{listener, POLLIN, 0};
  if (::poll(&p, 1, ms) <= 0) return -1;
  return ::accept4(listener, nullptr, nullptr, SOCK_CLOEXEC);
}

// Reads a stream for `ms`; returns the number of complete CoT events.
int Events(int fd, int ms, std::string* text) {
  ReceiveFor(fd, ms, [&](std::string_view piece) { text->append(piece); });
  int events = 0;
  for (std::size_t at = 0; (at = text->find("</event>", at)) != std::string::npos; ++at) ++events;
  return events;
}

nlohmann::json OutputOf(const nlohmann::json& health, const std::string& kind,
                        const std::string& transport) {
  for (const auto& o : health.at("c2"))
    if (o["kind"] == kind && o["transport"] == transport) return o;
  return nullptr;
}

TEST(C2Live, DemoFeedsCotUdpAsterixUdpAndATcpReceiverThatRestarts) {
  const std::string dir = skywatch::testing::MakeTempDir("c2-live");
  const int cot_udp = Bound(SOCK_DGRAM), asterix_udp = Bound(SOCK_DGRAM);
  int tak = Bound(SOCK_STREAM);
  ASSERT_GE(cot_udp, 0);
  ASSERT_GE(asterix_udp, 0);
  ASSERT_GE(tak, 0);
  const int tak_port = PortOf(tak);
  const auto addr = [](int port) { return "\"127.0.0.1:" + std::to_string(port) + "\""; };
  const std::string config = dir + "/site.json";
  std::ofstream(config) << R"({"source": {"type": "demo", "cameras": "simulated"},
    "c2": {"site": {"lat_deg": 51.1789, "lon_deg": -1.8262, "alt_m": 100},
           "outputs": [{"kind": "cot", "transport": "udp", "address": )"
                        << addr(PortOf(cot_udp)) << R"(, "affiliation": "h"},
                       {"kind": "asterix", "address": )"
                        << addr(PortOf(asterix_udp)) << R"(, "sac": 25, "sic": 100},
                       {"kind": "cot", "transport": "tcp", "address": )"
                        << addr(tak_port) << R"(, "rate_hz": 5}]}})";
  testing::ServeProcess serve(
      {"serve", "--config", config, "--db", dir + "/s.db", "--listen", "127.0.0.1:0"});
  const auto listening = serve.WaitFor(std::regex("listening on http://127\\.0\\.0\\.1:(\\d+)"));
  ASSERT_FALSE(listening.empty()) << serve.err;
  testing::HttpClient http(static_cast<unsigned short>(std::stoi(listening[1])));

  // UDP: CoT events and CAT062 blocks, each a whole message per datagram.
  const auto cot = Datagrams(cot_udp, 8000);
  ASSERT_GE(cot.size(), 10u) << serve.err;
  for (const std::string& d : cot) {
    EXPECT_EQ(d.rfind("<?xml", 0), 0u);
    EXPECT_NE(d.find("type=\"a-h-A"), std::string::npos);
    // The track's class from the TrackUpdate: the demo's candidates are not
    // classified, so every track is unknown with score 1.
    EXPECT_NE(d.find("; class unknown p=1.00</remarks>"), std::string::npos) << d;
    EXPECT_EQ(d.size() - d.rfind("</event>"), 8u) << "one whole event a datagram";
  }
  const auto blocks = Datagrams(asterix_udp, 2000);
  ASSERT_GE(blocks.size(), 5u);
  for (const std::string& b : blocks) {
    ASSERT_GE(b.size(), 3u);
    EXPECT_EQ(static_cast<unsigned char>(b[0]), 62);
    EXPECT_EQ((static_cast<unsigned char>(b[1]) << 8 | static_cast<unsigned char>(b[2])),
              static_cast<int>(b.size()));
  }

  // TCP: a stream of events, then the receiver goes away for 3 s.
  int conn = Accept(tak, 5000);
  ASSERT_GE(conn, 0) << serve.err;
  std::string first;
  EXPECT_GE(Events(conn, 3000, &first), 5);
  const double fps_before = http.Get("/api/v1/health").Json().value("fps", 0.0);
  ::close(conn);
  ::close(tak);
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const nlohmann::json during = http.Get("/api/v1/health").Json();
  const nlohmann::json tcp_during = OutputOf(during, "cot", "tcp");
  ASSERT_TRUE(tcp_during.is_object()) << during.dump();
  EXPECT_FALSE(tcp_during["connected"].get<bool>()) << tcp_during.dump();
  EXPECT_GT(tcp_during["lost"].get<int>(), 0) << tcp_during.dump();
  EXPECT_GT(during.value("fps", 0.0), 0.7 * fps_before) << "the engine slowed during the outage";

  tak = Bound(SOCK_STREAM, tak_port);
  ASSERT_GE(tak, 0);
  conn = Accept(tak, 5000);
  ASSERT_GE(conn, 0) << "serve did not reconnect";
  std::string second;
  EXPECT_GE(Events(conn, 3000, &second), 5);
  EXPECT_EQ(second.rfind("<?xml", 0), 0u) << "the new stream starts with a whole event";
  const nlohmann::json after = http.Get("/api/v1/health").Json();
  const nlohmann::json tcp_after = OutputOf(after, "cot", "tcp");
  EXPECT_TRUE(tcp_after["connected"].get<bool>()) << tcp_after.dump();
  // Lost: only the outage's (5 sets/s of the demo's few tracks for 3 s and
  // up to the 1 s reconnect), none before it and none after the reconnect.
  const int lost = tcp_after["lost"].get<int>();
  EXPECT_GE(lost, tcp_during["lost"].get<int>());
  EXPECT_LT(lost, 5 * 8 * 5) << tcp_after.dump();
  Events(conn, 1500, &second);
  const nlohmann::json later = OutputOf(http.Get("/api/v1/health").Json(), "cot", "tcp");
  EXPECT_EQ(later["lost"].get<int>(), lost) << "lost after the reconnect";
  EXPECT_GT(later["sent"].get<int>(), tcp_after["sent"].get<int>());
  EXPECT_EQ(tcp_after["dropped_frames"], 0);
  const nlohmann::json udp_after = OutputOf(after, "cot", "udp");
  EXPECT_GT(udp_after["sent"].get<int>(), 10);
  EXPECT_EQ(udp_after["lost"], 0);
  EXPECT_GT(OutputOf(after, "asterix", "udp")["sent"].get<int>(), 5);
  std::cout << "fps before " << fps_before << ", during the outage " << during.value("fps", 0.0)
            << "; c2 " << later.dump() << "\n";
  ::close(conn);
  ::close(tak);
  ::close(cot_udp);
  ::close(asterix_udp);
  EXPECT_EQ(serve.Stop(SIGTERM), 0) << serve.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skywatch::server
