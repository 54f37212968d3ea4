#include "tests/server/test_client.h"

#include <thread>

namespace skywatch::server::testing {

void HttpClient::Connect() {
  stream_ = std::make_unique<beast::tcp_stream>(ioc_);
  stream_->connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
  buffer_.clear();
}

HttpResult HttpClient::Request(http::verb method, const std::string& target,
                               const std::string& token, const std::string& body,
                               const std::string& content_type) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!stream_) Connect();
    http::request<http::string_body> request{method, target, 11};
    request.set(http::field::host, "127.0.0.1");
    request.keep_alive(true);
    if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
    if (!body.empty() || method == http::verb::put || method == http::verb::post) {
      request.set(http::field::content_type, content_type);
      request.body() = body;
    }
    request.prepare_payload();
    beast::error_code ec;
    stream_->expires_after(std::chrono::seconds(10));
    http::write(*stream_, request, ec);
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 << 20);
    parser.skip(method == http::verb::head);  // a HEAD response has no body
    if (!ec) http::read(*stream_, buffer_, parser, ec);
    if (ec) {
      stream_.reset();  // the server closed a kept-alive connection: retry once
      if (attempt == 0) continue;
      throw beast::system_error(ec);
    }
    HttpResult result;
    result.raw = parser.release();
    result.status = static_cast<int>(result.raw.result_int());
    result.body = result.raw.body();
    result.content_type = std::string(result.raw[http::field::content_type]);
    if (!result.raw.keep_alive()) stream_.reset();
    return result;
  }
  return {};
}

std::string RawExchange(unsigned short port, const std::string& bytes,
                        std::chrono::milliseconds timeout) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  beast::error_code ec;
  net::write(stream.socket(), net::buffer(bytes), ec);
  stream.socket().shutdown(tcp::socket::shutdown_send, ec);
  std::string out;
  char chunk[4096];
  stream.expires_after(timeout);
  for (;;) {
    const std::size_t n = stream.read_some(net::buffer(chunk), ec);
    out.append(chunk, n);
    if (ec) break;
  }
  return out;
}

int StatusOf(const std::string& text) {
  if (text.compare(0, 9, "HTTP/1.1 ") != 0 || text.size() < 12) return 0;
  return std::stoi(text.substr(9, 3));
}

WsClient::WsClient(unsigned short port, const std::string& target, const std::string& token,
                   int receive_buffer_bytes)
    : ws_(ioc_) {
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.open(tcp::v4());
  if (receive_buffer_bytes > 0) {
    socket.set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes));
  }
  beast::get_lowest_layer(ws_).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  ws_.set_option(
      beast::websocket::stream_base::decorator([token](beast::websocket::request_type& request) {
        if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
      }));
  beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
  ws_.handshake("127.0.0.1", target);
  beast::get_lowest_layer(ws_).expires_never();
}

std::optional<std::string> WsClient::Read(std::chrono::milliseconds timeout) {
  // The handler may outlive this call (a read that ignores the cancel), so
  // it owns what it writes to.
  struct Outcome {
    bool done = false;
    std::optional<std::string> text;
  };
  auto outcome = std::make_shared<Outcome>();
  buffer_.clear();
  ws_.async_read(buffer_, [outcome, this](beast::error_code ec, std::size_t) {
    outcome->done = true;
    if (!ec) outcome->text = beast::buffers_to_string(buffer_.data());
  });
  ioc_.restart();
  ioc_.run_for(timeout);
  if (!outcome->done) {
    // Timed out: cancel the read and let its handler run, for at most a
    // second (an unbounded run() here once hung a test for 600 s); then
    // close the socket: this client is done.
    beast::get_lowest_layer(ws_).cancel();
    ioc_.restart();
    ioc_.run_for(std::chrono::seconds(1));
    if (!outcome->done) {
      beast::error_code ignored;
      beast::get_lowest_layer(ws_).socket().close(ignored);
      ioc_.restart();
      ioc_.run_for(std::chrono::seconds(1));
    }
  }
  return outcome->text;
}

std::optional<nlohmann::json> WsClient::ReadJson(std::chrono::milliseconds timeout) {
  const auto text = Read(timeout);
  if (!text) return std::nullopt;
  return nlohmann::json::parse(*text);
}

std::optional<nlohmann::json> WsClient::ReadType(const std::string& type,
                                                 std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    auto message = ReadJson(std::max(left, std::chrono::milliseconds(1)));
    if (!message) return std::nullopt;
    if (message->value("type", "") == type) return message;
  }
  return std::nullopt;
}

}  // namespace skywatch::server::testing
