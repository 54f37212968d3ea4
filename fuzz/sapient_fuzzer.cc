// The live SAPIENT node's input (docs/c2.md "Live SAPIENT"): the bytes a
// peer sends over TCP, cut into the chunks a socket may deliver (the first
// byte picks the chunk size), read by one SapientSession from its
// connection on. Whatever the peer sends (broken framing, a length over the
// limit, messages that are no SapientMessage, tasks of every kind, before
// or after the RegistrationAck) must never throw, crash or be undefined, and
// everything the node sends back must be one well-framed SapientMessage
// that parses. A frame set and a heartbeat follow, in whatever state the
// peer's bytes left the session.
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string_view>

#include "engine/c2/sapient_node.h"
#include "engine/c2/sapient_session.h"
#include "fuzz/fuzz_input.h"

namespace {

using namespace skywatch;

void CheckSent(const std::vector<std::string>& messages) {
  for (const std::string& m : messages) {
    std::uint32_t length = 0;
    if (m.size() >= 4) std::memcpy(&length, m.data(), 4);  // little-endian host
    if (m.size() < 4 || length != m.size() - 4 ||
        c2::DecodeSapientIncoming(std::string_view(m).substr(4)).kind ==
            c2::SapientIncoming::Kind::kUnreadable) {
      std::cerr << "the node sent a message that is not one framed SapientMessage (" << m.size()
                << " bytes)\n";
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  const std::string_view stream(reinterpret_cast<const char*>(data) + 1, size - 1);
  const GeodeticPoint site{51.1789, -1.8262, 100.0};
  const c2::UtcNs epoch = 1'780'000'000'000'000'000;  // 2026-05-28
  c2::C2Options options;
  options.sapient.node_id = "0b8f1e6c-3f5a-4c1e-9a57-2d8c6b1f4e20";
  options.sapient.session_start = epoch;
  options.sapient.heartbeat_s = 1;
  options.sapient.cameras = {"cam1", "cam2"};
  c2::SapientSession session(options, site, epoch);
  c2::UtcNs now = epoch;
  CheckSent(session.OnConnected(now));
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    now += 10'000'000;
    CheckSent(session.OnReceived(stream.substr(at, chunk), now));
  }
  c2::C2Frame frame;
  frame.frame = 1;
  frame.t = 0.1;
  c2::C2Track track;
  track.id = 7;
  track.position = Eigen::Vector3d(10, 20, 30);
  frame.tracks.push_back(track);
  CheckSent(session.OnFrame(frame));
  CheckSent(session.OnTick(now + 2'000'000'000, {{"cam1", "ok"}, {"cam2", "lost"}}));
  (void)session.protocol_error();
  return 0;
}
