#pragma once
// The HTTP/1.1 + WebSocket server on one port (Boost.Beast 1.74, the shape of
// its advanced server example): Listener -> HttpSession -> WebSocketSession.
// Every session lives on its own strand; nothing on the async path throws
// (error_code). docs/server.md describes the limits and the stream policy.
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "db/store.h"
#include "engine/events/events.h"
#include "server/http/api.h"
#include "server/http/auth.h"
#include "server/http/hub.h"
#include "server/http/metrics.h"

namespace skywatch::server {

struct ServerOptions {
  std::string address = "127.0.0.1";
  unsigned short port = 8080;  // 0: an ephemeral port (tests)
  std::string web_root;        // the console's static files; empty: none
  int threads = 2;

  std::size_t body_limit = 1 << 20;     // bytes; larger bodies get 413
  std::size_t header_limit = 16 << 10;  // bytes; larger headers get 431
  double read_timeout_s = 30;           // a whole request, headers and body
  double write_timeout_s = 30;

  // WebSocket stream (docs/server.md "Slow clients").
  std::size_t ws_max_queue = 256;  // queued messages per client; more: closed
  int ws_max_dropped = 50;         // tracks frames replaced without one write completing: closed
  std::size_t ws_read_limit = 64 << 10;  // largest client message
  int ws_send_buffer_bytes = 0;          // SO_SNDBUF of stream sockets; 0: system default
  double health_interval_s = 1.0;        // "health" pushed to every client

  HubOptions hub;
  ApiOptions api;
  void Check() const;
};

// "127.0.0.1:8080" -> address and port; InputError naming `flag` otherwise.
void ParseListenAddress(const std::string& text, const std::string& flag, ServerOptions* options);

class Listener;

class Server {
 public:
  // `env_admin_token`: SKYWATCH_ADMIN_TOKEN's value, if set.
  Server(ServerOptions options, db::Store& store, events::EventBus& bus,
         std::optional<std::string> env_admin_token);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds (InputError if the address cannot be used) and starts the threads.
  void Start();
  // Stops accepting, closes the clients, joins the threads. Idempotent.
  void Stop();

  unsigned short port() const { return port_; }
  const ServerOptions& options() const { return options_; }
  Auth& auth() { return *auth_; }
  Hub& hub() { return *hub_; }
  Api& api() { return *api_; }
  Metrics& metrics() { return metrics_; }

 private:
  void ScheduleHealth();

  ServerOptions options_;
  db::Store& store_;
  events::EventBus& bus_;
  Metrics metrics_;
  // An io_context whose services can be shut down (pending handlers, and the
  // sessions they own, destroyed) before the objects that hold its executors
  // (the Hub's strand) and are referred to by the sessions (Api) go, while the
  // services themselves still exist: the teardown ~Server needs.
  class IoContext : public boost::asio::io_context {
   public:
    using boost::asio::execution_context::shutdown;
    using boost::asio::io_context::io_context;
  };

  std::unique_ptr<IoContext> ioc_;
  std::unique_ptr<Auth> auth_;
  std::shared_ptr<Hub> hub_;
  std::unique_ptr<Api> api_;
  std::shared_ptr<Listener> listener_;
  std::unique_ptr<boost::asio::steady_timer> health_timer_;
  std::vector<std::thread> threads_;
  unsigned short port_ = 0;
  bool running_ = false;
};

}  // namespace skywatch::server
