#pragma once
// Sends MAVLink frames over UDP and receives the vehicle's replies
// (non-blocking). Addresses as "udp:HOST:PORT" (IPv4).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace skywatch::mavlink {

class UdpLink {
 public:
  // Throws InputError for a malformed address or a socket that cannot open.
  explicit UdpLink(const std::string& address);
  ~UdpLink();
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  // At most one frame every kMinSendIntervalUs (2000 a second: 40 times a
  // real 25 Hz set-point stream), so a local receiver keeps up.
  static constexpr int kMinSendIntervalUs = 500;
  bool Send(const std::vector<std::uint8_t>& frame);
  // Whatever has arrived (non-blocking); empty if nothing.
  std::vector<std::uint8_t> Receive();
  std::uint64_t sent() const { return sent_; }

 private:
  int fd_ = -1;
  std::vector<std::uint8_t> addr_;  // sockaddr_in bytes
  std::uint64_t sent_ = 0;
  std::chrono::steady_clock::time_point next_send_{};
};

}  // namespace skywatch::mavlink
