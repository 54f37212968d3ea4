#include "server/app/c2_link.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace skywatch::server {
namespace {

using Clock = std::chrono::steady_clock;

sockaddr_in SocketAddress(const C2Address& a) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_port = htons(static_cast<std::uint16_t>(a.port));
  ::inet_pton(AF_INET, a.host.c_str(), &s.sin_addr);
  return s;
}

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

class UdpLink : public C2Link {
 public:
  explicit UdpLink(const C2Address& a) : to_(SocketAddress(a)) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) error_ = Errno("socket");
    const unsigned char ttl = 1;  // multicast stays on the site's network
    if (fd_ >= 0) ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  }
  ~UdpLink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  bool Send(const std::string& m) override {
    if (fd_ < 0) return false;
    const auto n =
        ::sendto(fd_, m.data(), m.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
    if (n == static_cast<ssize_t>(m.size())) return true;
    error_ = Errno("sendto");  // e.g. ECONNREFUSED from an earlier datagram, EAGAIN
    return false;
  }
  bool Open() override { return fd_ >= 0; }
  std::string Receive() override { return ""; }
  bool connected() const override { return fd_ >= 0; }
  std::uint64_t connections() const override { return fd_ >= 0 ? 1 : 0; }
  std::string last_error() const override { return error_; }

 private:
  sockaddr_in to_;
  int fd_ = -1;
  std::string error_;
};

class TcpClientLink : public C2Link {
 public:
  TcpClientLink(const C2Address& a, C2LinkOptions o) : to_(SocketAddress(a)), options_(o) {}
  ~TcpClientLink() override { Close(); }

  bool Open() override { return fd_ >= 0 || Connect(); }

  bool Send(const std::string& m) override {
    // Never connects: only Open() does, so the caller learns of a new
    // connection (and says what opens a session, e.g. SAPIENT's
    // registration) before any other message goes on it. Sending on a
    // reconnect made here put a detection report first on the new
    // connection (SapientLive.DemoRegisters... failed once so).
    if (fd_ < 0) {
      error_ = error_.empty() ? "not connected" : error_;
      return false;
    }
    std::size_t done = 0;
    const auto end = Clock::now() + options_.send_timeout;
    while (done < m.size()) {
      const auto n = ::send(fd_, m.data() + done, m.size() - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
        pollfd p{fd_, POLLOUT, 0};
        if (left.count() > 0 && ::poll(&p, 1, static_cast<int>(left.count())) > 0) continue;
        error_ = "send: the receiver does not keep up (timeout)";
      } else {
        error_ = Errno("send");
      }
      Close();  // a half-sent message would corrupt the stream: start again
      return false;
    }
    return true;
  }
  std::string Receive() override {
    std::string out;
    char buffer[4096];
    while (fd_ >= 0) {
      const auto n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n > 0) {
        out.append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      error_ = n == 0 ? "the receiver closed the connection" : Errno("recv");
      Close();
    }
    return out;
  }
  bool connected() const override { return fd_ >= 0; }
  std::uint64_t connections() const override { return connections_; }
  std::string last_error() const override { return error_; }

 private:
  bool Connect() {
    const auto now = Clock::now();
    if (now < next_attempt_) return false;
    next_attempt_ = now + options_.retry_interval;
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
      error_ = Errno("socket");
      return false;
    }
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) != 0) {
      if (errno != EINPROGRESS) {
        error_ = Errno("connect");
        Close();
        return false;
      }
      pollfd p{fd_, POLLOUT, 0};
      int so_error = 0;
      socklen_t len = sizeof so_error;
      if (::poll(&p, 1, static_cast<int>(options_.connect_timeout.count())) <= 0) {
        error_ = "connect: timeout";
        Close();
        return false;
      }
      ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &so_error, &len);
      if (so_error != 0) {
        error_ = std::string("connect: ") + std::strerror(so_error);
        Close();
        return false;
      }
    }
    // A client connecting to a free local port in the ephemeral range can be
    // given that port as its own and connect to itself (TCP simultaneous
    // open): that is no receiver, and it would hold the receiver's port.
    sockaddr_in local{};
    socklen_t len = sizeof local;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len) == 0 &&
        local.sin_port == to_.sin_port && local.sin_addr.s_addr == to_.sin_addr.s_addr) {
      error_ = "connect: connected to itself (no receiver on the port)";
      Close();
      return false;
    }
    ++connections_;
    return true;
  }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  sockaddr_in to_;
  C2LinkOptions options_;
  int fd_ = -1;
  std::uint64_t connections_ = 0;
  Clock::time_point next_attempt_{};
  std::string error_;
};

}  // namespace

const char* C2TransportName(C2Transport t) { return t == C2Transport::kUdp ? "udp" : "tcp"; }

C2Address ParseC2Address(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("expected \"a.b.c.d:port\"");
  C2Address a;
  a.host = text.substr(0, colon);
  in_addr ip{};
  if (::inet_pton(AF_INET, a.host.c_str(), &ip) != 1)
    throw std::invalid_argument("'" + a.host + "' is not an IPv4 address (a.b.c.d)");
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("port '" + port + "' is not a number");
  a.port = std::stoi(port);
  if (a.port < 1 || a.port > 65535) throw std::invalid_argument("port must be in [1, 65535]");
  return a;
}

std::unique_ptr<C2Link> MakeC2Link(C2Transport transport, const C2Address& address,
                                   C2LinkOptions options) {
  if (transport == C2Transport::kUdp) return std::make_unique<UdpLink>(address);
  return std::make_unique<TcpClientLink>(address, options);
}

}  // namespace skywatch::server
