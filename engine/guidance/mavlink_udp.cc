#include "engine/guidance/mavlink_udp.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "engine/core/error.h"

namespace skywatch::mavlink {

UdpLink::UdpLink(const std::string& address) {
  const std::string prefix = "udp:";
  const auto colon = address.rfind(':');
  if (address.rfind(prefix, 0) != 0 || colon == std::string::npos || colon < prefix.size()) {
    throw InputError("--mavlink " + address + ": expected udp:HOST:PORT");
  }
  const std::string host = address.substr(prefix.size(), colon - prefix.size());
  const std::string port_text = address.substr(colon + 1);
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || port <= 0 || port > 65535) {
    throw InputError("--mavlink " + address + ": port must be 1-65535");
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &sa.sin_addr) != 1) {
    throw InputError("--mavlink " + address + ": HOST must be an IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) throw InputError("--mavlink " + address + ": cannot open a UDP socket");
  ::fcntl(fd_, F_SETFL, O_NONBLOCK);
  addr_.resize(sizeof(sa));
  std::memcpy(addr_.data(), &sa, sizeof(sa));
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpLink::Send(const std::vector<std::uint8_t>& frame) {
  // Paced: UDP has no back-pressure and the simulator produces frames far
  // faster than real time; a receiver on the same machine whose socket
  // buffer overflows would silently lose them.
  const auto now = std::chrono::steady_clock::now();
  if (now < next_send_) std::this_thread::sleep_until(next_send_);
  next_send_ = std::max(now, next_send_) + std::chrono::microseconds(kMinSendIntervalUs);
  const auto n =
      ::sendto(fd_, frame.data(), frame.size(), 0, reinterpret_cast<const sockaddr*>(addr_.data()),
               static_cast<socklen_t>(addr_.size()));
  if (n == static_cast<ssize_t>(frame.size())) {
    ++sent_;
    return true;
  }
  return false;
}

std::vector<std::uint8_t> UdpLink::Receive() {
  std::vector<std::uint8_t> out;
  std::uint8_t buf[2048];
  while (true) {
    const auto n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

}  // namespace skywatch::mavlink
