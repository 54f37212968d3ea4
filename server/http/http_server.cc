#include "server/http/http_server.h"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>

#include "engine/core/error.h"
#include "engine/core/log_line.h"

namespace skywatch::server {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {
std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}
}  // namespace

// ---- WebSocket session --------------------------------------------------------
// One write in flight; a queue behind it. A new tracks frame replaces a queued
// (not yet written) one: a slow client only ever gets the newest. A client that
// has ws_max_dropped frames replaced before one write completes, or whose queue
// exceeds ws_max_queue, is closed: it must never hold memory or the others up.
class WebSocketSession : public StreamClient,
                         public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(tcp::socket&& socket, std::shared_ptr<Hub> hub, Metrics& metrics,
                   const ServerOptions& options)
      : ws_(std::move(socket)), hub_(std::move(hub)), metrics_(metrics), options_(options) {
    if (options_.ws_send_buffer_bytes > 0) {
      beast::error_code ec;
      beast::get_lowest_layer(ws_).socket().set_option(
          net::socket_base::send_buffer_size(options_.ws_send_buffer_bytes), ec);
    }
  }

  ~WebSocketSession() override {
    if (counted_) --metrics_.ws_clients;
  }

  void Run(Request request) {
    beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts from here
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& response) { response.set(http::field::server, "skywatch"); }));
    ws_.read_message_max(options_.ws_read_limit);
    ws_.text(true);
    ws_.async_accept(request,
                     beast::bind_front_handler(&WebSocketSession::OnAccept, shared_from_this()));
  }

  void Send(std::shared_ptr<const std::string> message, MessageKind kind) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), message = std::move(message),
                                   kind]() mutable { self->OnSend(std::move(message), kind); });
  }

  void Close() override {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closed_) return;
      self->closed_ = true;
      if (self->writing_ || !self->accepted_) {
        self->CloseSocket();
        return;
      }
      self->ws_.async_close(websocket::close_code::going_away,
                            [self](beast::error_code) { self->CloseSocket(); });
    });
  }

 private:
  struct Outgoing {
    std::shared_ptr<const std::string> data;
    MessageKind kind;
  };

  void OnAccept(beast::error_code ec) {
    if (ec) {
      ++metrics_.ws_bad_frames;
      return;
    }
    accepted_ = true;
    counted_ = true;
    ++metrics_.ws_clients;
    hub_->Join(shared_from_this());
    DoRead();
  }

  void DoRead() {
    ws_.async_read(read_buffer_,
                   beast::bind_front_handler(&WebSocketSession::OnRead, shared_from_this()));
  }

  void OnRead(beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec != websocket::error::closed && ec != net::error::operation_aborted && !closed_) {
        ++metrics_.ws_bad_frames;  // bad frame, too large, reset, timeout
      }
      closed_ = true;
      CloseSocket();
      return;
    }
    read_buffer_.consume(read_buffer_.size());  // client messages carry no commands yet
    DoRead();
  }

  void OnSend(std::shared_ptr<const std::string> message, MessageKind kind) {
    if (closed_) return;
    if (kind != MessageKind::kOther) {
      // Latest wins per kind. Skip the front when it is being written: its
      // buffer must stay as is.
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) {
        if (queue_[i].kind == kind) {
          queue_[i].data = std::move(message);
          ++metrics_.ws_tracks_replaced;
          if (++dropped_since_write_ > options_.ws_max_dropped) CloseSlow();
          return;
        }
      }
    }
    queue_.push_back({std::move(message), kind});
    if (queue_.size() > options_.ws_max_queue) {
      CloseSlow();
      return;
    }
    if (!writing_ && accepted_) DoWrite();
  }

  void DoWrite() {
    writing_ = true;
    ws_.async_write(net::buffer(*queue_.front().data),
                    beast::bind_front_handler(&WebSocketSession::OnWrite, shared_from_this()));
  }

  void OnWrite(beast::error_code ec, std::size_t) {
    writing_ = false;
    if (ec) {
      closed_ = true;
      CloseSocket();
      return;
    }
    ++metrics_.ws_messages_sent;
    dropped_since_write_ = 0;
    queue_.pop_front();
    if (!queue_.empty() && !closed_) DoWrite();
  }

  void CloseSlow() {
    if (closed_) return;
    closed_ = true;
    ++metrics_.ws_closed_slow;
    CloseSocket();  // no close handshake: the client is not reading anyway
  }

  void CloseSocket() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer read_buffer_;
  std::shared_ptr<Hub> hub_;
  Metrics& metrics_;
  const ServerOptions& options_;
  std::deque<Outgoing> queue_;
  bool writing_ = false;
  bool accepted_ = false;
  bool closed_ = false;
  bool counted_ = false;
  int dropped_since_write_ = 0;
};

// ---- HTTP session ---------------------------------------------------------------
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Api& api, std::shared_ptr<Hub> hub, Metrics& metrics,
              const ServerOptions& options)
      : stream_(std::move(socket)),
        api_(api),
        hub_(std::move(hub)),
        metrics_(metrics),
        options_(options) {}

  void Run() {
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
  }

 private:
  void DoRead() {
    parser_.emplace();
    parser_->body_limit(options_.body_limit);
    parser_->header_limit(static_cast<std::uint32_t>(options_.header_limit));
    stream_.expires_after(Seconds(options_.read_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
  }

  void OnRead(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) return DoClose();
    if (ec) {
      if (ec.category() != http::make_error_code(http::error::end_of_stream).category()) {
        return;  // timeout, reset: nothing to answer; the stream closes itself
      }
      ++metrics_.http_malformed;
      ++metrics_.http_requests;
      http::status status = http::status::bad_request;
      std::string message = "malformed HTTP request: " + ec.message();
      if (ec == http::error::body_limit) {
        status = http::status::payload_too_large;
        message = "request body larger than " + std::to_string(options_.body_limit) + " bytes";
      } else if (ec == http::error::header_limit) {
        status = http::status::request_header_fields_too_large;
        message = "request header larger than " + std::to_string(options_.header_limit) + " bytes";
      }
      metrics_.CountStatus(static_cast<int>(status));
      return Write(ErrorResponse(status, message, 11, false));
    }
    Request request = parser_->release();
    if (websocket::is_upgrade(request)) {
      const std::string target(request.target());
      const std::string path = target.substr(0, target.find('?'));
      if (path != std::string(kApiPrefix) + "/stream") {
        return Write(ErrorResponse(http::status::not_found, "no WebSocket at " + path,
                                   request.version(), false));
      }
      auto authorized = api_.AuthorizeStream(request);
      if (auto* denied = std::get_if<Response>(&authorized)) {
        denied->keep_alive(false);
        return Write(std::move(*denied));
      }
      std::make_shared<WebSocketSession>(stream_.release_socket(), hub_, metrics_, options_)
          ->Run(std::move(request));
      return;
    }
    Write(api_.Handle(request));
  }

  void Write(Response&& response) {
    response_ = std::make_shared<Response>(std::move(response));
    stream_.expires_after(Seconds(options_.write_timeout_s));
    http::async_write(stream_, *response_,
                      beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this(),
                                                response_->need_eof()));
  }

  void OnWrite(bool close, beast::error_code ec, std::size_t) {
    if (ec) return;
    if (close) return DoClose();
    response_.reset();
    DoRead();
  }

  void DoClose() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
  Api& api_;
  std::shared_ptr<Hub> hub_;
  Metrics& metrics_;
  const ServerOptions& options_;
};

// ---- listener -------------------------------------------------------------------
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint, Api& api, std::shared_ptr<Hub> hub,
           Metrics& metrics, const ServerOptions& options)
      : ioc_(ioc),
        acceptor_(net::make_strand(ioc)),
        retry_(acceptor_.get_executor()),
        api_(api),
        hub_(std::move(hub)),
        metrics_(metrics),
        options_(options) {
    beast::error_code ec;
    const std::string where =
        endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw InputError("--listen " + where + ": " + ec.message());
  }

  unsigned short port() const { return acceptor_.local_endpoint().port(); }

  void Run() { DoAccept(); }

  void Stop() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      self->retry_.cancel();
      self->acceptor_.close(ec);
    });
  }

 private:
  void DoAccept() {
    acceptor_.async_accept(net::make_strand(ioc_),
                           beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
  }

  void OnAccept(beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) {
      // E.g. out of file descriptors: wait a little instead of spinning.
      LogLine("skywatch serve: accept: ", ec.message());
      retry_.expires_after(std::chrono::milliseconds(100));
      retry_.async_wait([self = shared_from_this()](beast::error_code wait_ec) {
        if (!wait_ec) self->DoAccept();
      });
      return;
    }
    std::make_shared<HttpSession>(std::move(socket), api_, hub_, metrics_, options_)->Run();
    DoAccept();
  }

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer retry_;
  Api& api_;
  std::shared_ptr<Hub> hub_;
  Metrics& metrics_;
  const ServerOptions& options_;
};

// ---- server ---------------------------------------------------------------------
void ServerOptions::Check() const {
  if (threads < 1) throw std::invalid_argument("ServerOptions.threads must be >= 1");
  if (body_limit == 0) throw std::invalid_argument("ServerOptions.body_limit must be > 0");
  if (!(read_timeout_s > 0))
    throw std::invalid_argument("ServerOptions.read_timeout_s must be > 0");
  if (!(write_timeout_s > 0)) {
    throw std::invalid_argument("ServerOptions.write_timeout_s must be > 0");
  }
  if (ws_max_queue < 4) throw std::invalid_argument("ServerOptions.ws_max_queue must be >= 4");
  if (ws_max_dropped < 1) throw std::invalid_argument("ServerOptions.ws_max_dropped must be >= 1");
  if (!(health_interval_s > 0)) {
    throw std::invalid_argument("ServerOptions.health_interval_s must be > 0");
  }
}

void ParseListenAddress(const std::string& text, const std::string& flag, ServerOptions* options) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw InputError(flag + " " + text + ": expected ADDRESS:PORT, e.g. 127.0.0.1:8080");
  }
  std::string address = text.substr(0, colon);
  if (address.size() > 2 && address.front() == '[' && address.back() == ']') {
    address = address.substr(1, address.size() - 2);
  }
  beast::error_code ec;
  net::ip::make_address(address, ec);
  if (ec) throw InputError(flag + " " + text + ": '" + address + "' is not an IP address");
  const std::string port = text.substr(colon + 1);
  long value = 0;
  for (char c : port) {
    if (c < '0' || c > '9' || value > 65535) {
      throw InputError(flag + " " + text + ": port must be a number 0..65535");
    }
    value = value * 10 + (c - '0');
  }
  if (value > 65535) throw InputError(flag + " " + text + ": port must be a number 0..65535");
  options->address = address;
  options->port = static_cast<unsigned short>(value);
}

Server::Server(ServerOptions options, db::Store& store, events::EventBus& bus,
               std::optional<std::string> env_admin_token)
    : options_(std::move(options)),
      store_(store),
      bus_(bus),
      ioc_(std::make_unique<IoContext>(options_.threads)) {
  options_.Check();
  auth_ = std::make_unique<Auth>(store_, std::move(env_admin_token));
  hub_ = std::make_shared<Hub>(*ioc_, store_, metrics_, options_.hub);
  api_ = std::make_unique<Api>(store_, *auth_, hub_, metrics_, StaticFiles(options_.web_root),
                               options_.api);
}

Server::~Server() {
  Stop();
  // Teardown order: the sessions (owned by pending handlers) die first, while
  // the Api, Hub and Metrics they refer to live; then the Hub, whose strand
  // must unlink from the io_context's strand service while that service
  // still exists; the io_context last. Resetting the io_context first freed
  // the strand service before the Hub's strand (ASan: heap-use-after-free).
  listener_.reset();
  health_timer_.reset();
  ioc_->shutdown();
  api_.reset();
  hub_.reset();
  ioc_.reset();
}

void Server::Start() {
  if (running_) return;
  beast::error_code ec;
  const auto address = net::ip::make_address(options_.address, ec);
  if (ec) throw InputError("--listen " + options_.address + ": not an IP address");
  listener_ = std::make_shared<Listener>(*ioc_, tcp::endpoint(address, options_.port), *api_, hub_,
                                         metrics_, options_);
  port_ = listener_->port();
  hub_->Attach(bus_);
  listener_->Run();
  health_timer_ = std::make_unique<net::steady_timer>(*ioc_);
  ScheduleHealth();
  running_ = true;
  for (int i = 0; i < options_.threads; ++i) threads_.emplace_back([this] { ioc_->run(); });
}

void Server::ScheduleHealth() {
  health_timer_->expires_after(Seconds(options_.health_interval_s));
  health_timer_->async_wait([this](beast::error_code ec) {
    if (ec) return;
    hub_->PublishHealth();
    ScheduleHealth();
  });
}

void Server::Stop() {
  if (!running_) return;
  running_ = false;
  hub_->Detach();
  listener_->Stop();
  net::post(*ioc_, [this] { health_timer_->cancel(); });
  hub_->CloseAll();
  // Let the close frames go out, then stop whatever is left (idle keep-alive
  // connections, clients that do not answer the close).
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ioc_->stop();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

}  // namespace skywatch::server
