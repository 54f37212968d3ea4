#pragma once
// The transports of the live C2 outputs (docs/c2.md "Live outputs"): a UDP
// sender (unicast or multicast, one message a datagram) and a TCP client
// that reconnects. Both are used from one output's own thread and never
// block it for long: a send waits at most `send_timeout` for the socket, a
// connection attempt at most `connect_timeout`, and a client whose peer is
// gone tries again at most every `retry_interval` (in between, sends fail
// at once and the messages are counted lost). A TCP client also reads
// what the peer sends (SAPIENT's acks and tasks) without waiting.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace skywatch::server {

enum class C2Transport { kUdp, kTcp };
const char* C2TransportName(C2Transport transport);

struct C2Address {
  std::string host;  // IPv4 literal
  int port = 0;
};
// "a.b.c.d:port"; throws std::invalid_argument saying what is wrong.
C2Address ParseC2Address(const std::string& text);

struct C2LinkOptions {
  std::chrono::milliseconds connect_timeout{500};
  std::chrono::milliseconds send_timeout{500};
  std::chrono::milliseconds retry_interval{1000};
};

class C2Link {
 public:
  virtual ~C2Link() = default;
  // Connects when not connected (a TCP client: at most once a
  // retry_interval); true when connected.
  virtual bool Open() = 0;
  // False when the message could not be sent (it is lost; the caller
  // counts). Never connects: a closed link stays closed until Open().
  virtual bool Send(const std::string& message) = 0;
  // What the peer has sent since the last call, without waiting ("" for
  // UDP); a peer that closed the connection closes it here too.
  virtual std::string Receive() = 0;
  virtual bool connected() const = 0;
  // Connections made so far: a new value is a new connection (a protocol
  // with a session starts it again).
  virtual std::uint64_t connections() const = 0;
  virtual std::string last_error() const = 0;
};

std::unique_ptr<C2Link> MakeC2Link(C2Transport transport, const C2Address& address,
                                   C2LinkOptions options = {});

}  // namespace skywatch::server
