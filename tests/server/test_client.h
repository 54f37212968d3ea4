#pragma once
// Real-socket clients for the server tests: a Beast HTTP client, a Beast
// WebSocket client and raw TCP helpers for malformed input.
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

namespace skywatch::server::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct HttpResult {
  int status = 0;
  std::string body;
  std::string content_type;
  http::response<http::string_body> raw;
  nlohmann::json Json() const { return nlohmann::json::parse(body); }
};

// One keep-alive connection; reconnects when the server closed it.
class HttpClient {
 public:
  explicit HttpClient(unsigned short port) : port_(port) {}
  HttpResult Request(http::verb method, const std::string& target, const std::string& token = "",
                     const std::string& body = "",
                     const std::string& content_type = "application/json");
  HttpResult Get(const std::string& target, const std::string& token = "") {
    return Request(http::verb::get, target, token);
  }

 private:
  void Connect();
  unsigned short port_;
  net::io_context ioc_;
  std::unique_ptr<beast::tcp_stream> stream_;
  beast::flat_buffer buffer_;
};

// Sends `bytes` on a fresh connection, half-closes, returns all it reads
// until the server closes (or `timeout`).
std::string RawExchange(unsigned short port, const std::string& bytes,
                        std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));

// Status code of the first HTTP response line in `text`, or 0.
int StatusOf(const std::string& text);

class WsClient {
 public:
  // Throws beast::system_error if the handshake fails (e.g. 401).
  WsClient(unsigned short port, const std::string& target, const std::string& token,
           int receive_buffer_bytes = 0);
  // The next text message, or nullopt on close/error/timeout.
  std::optional<std::string> Read(std::chrono::milliseconds timeout);
  std::optional<nlohmann::json> ReadJson(std::chrono::milliseconds timeout);
  // Reads until a message of `type` arrives (others skipped).
  std::optional<nlohmann::json> ReadType(const std::string& type,
                                         std::chrono::milliseconds timeout);
  tcp::socket& socket() { return beast::get_lowest_layer(ws_).socket(); }
  beast::websocket::stream<beast::tcp_stream>& ws() { return ws_; }

 private:
  net::io_context ioc_;
  beast::websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
};

// Waits until `condition` holds or `timeout` passes; returns the condition.
template <class F>
bool WaitFor(F condition, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

}  // namespace skywatch::server::testing
