// The HTTP API in process (no socket): any route, any role, a hostile {id},
// query and body. Issue 20's rule for what a client sends: a 2xx, a 4xx or a
// documented 503, never another 5xx; every JSON answer parses and is valid
// UTF-8; nothing escapes Api::Handle. One API over one in-memory store lives
// for the whole run, so a body that a route accepted (a rig, a zone, a token)
// is state for the inputs after it.
//
// Input: byte 0 picks the route (past the last: a raw target under /),
// byte 1 the caller's role (admin, operator, viewer, none), then three parts
// split at the first two newlines: the text of every route parameter, the
// query, the body.
#include <boost/asio/io_context.hpp>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/store.h"
#include "engine/io/json_text.h"
#include "fuzz/fuzz_input.h"
#include "server/http/api.h"
#include "server/http/auth.h"
#include "server/http/hub.h"
#include "server/http/metrics.h"
#include "server/http/plan_api.h"
#include "server/http/static_files.h"

namespace {

using namespace skywatch;
using namespace skywatch::server;

struct World {
  boost::asio::io_context ioc;
  std::unique_ptr<db::Store> store = db::OpenSqliteStore(db::SqliteStoreOptions{});
  Metrics metrics;
  Auth auth{*store, std::nullopt};
  std::shared_ptr<Hub> hub = std::make_shared<Hub>(ioc, *store, metrics);
  std::unique_ptr<Api> api;
  std::vector<RouteInfo> routes;
  std::string tokens[3];  // viewer, operator, admin

  World() {
    ApiOptions options;
    options.routes = PlanRoutes();
    api = std::make_unique<Api>(*store, auth, hub, metrics, StaticFiles(""), options);
    routes = api->Routes();
    for (int r = 0; r < 3; ++r)
      tokens[r] = auth.CreateToken(static_cast<Role>(r), "fuzz", 1.0).first;
  }
};

World& TheWorld() {
  static World* world = new World();  // lives to the end of the process
  return *world;
}

// What a request line can carry: bytes above space, no DEL (Beast's parser
// refuses the others before a request reaches the API).
std::string TargetText(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u > 0x20 && u != 0x7f) out.push_back(c);
  }
  return out;
}

// Every route parameter ({id}, {name}, ...) becomes `id`; the search goes on
// after the text put in, so an `id` holding braces is not expanded again.
std::string ReplaceParams(const std::string& path, const std::string& id) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t open; (open = path.find('{', at)) != std::string::npos;) {
    const std::size_t close = path.find('}', open);
    if (close == std::string::npos) break;
    out.append(path, at, open - at).append(id);
    at = close + 1;
  }
  return out.append(path, at, std::string::npos);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  World& w = TheWorld();
  const std::string rest = fuzz::Text(data + 2, size - 2);
  const std::size_t a = rest.find('\n');
  const std::size_t b = a == std::string::npos ? a : rest.find('\n', a + 1);
  const std::string id = TargetText(rest.substr(0, a));
  const std::string query = a == std::string::npos ? "" : TargetText(rest.substr(a + 1, b - a - 1));
  const std::string body = b == std::string::npos ? "" : rest.substr(b + 1);

  Request request;
  const std::size_t route = data[0];
  if (route < w.routes.size()) {
    request.method(http::string_to_verb(w.routes[route].method));
    request.target("/api/v1" + ReplaceParams(w.routes[route].path, id) +
                   (query.empty() ? "" : "?" + query));
  } else {
    request.method(data[0] % 2 ? http::verb::get : http::verb::post);
    request.target("/" + id + (query.empty() ? "" : "?" + query));
  }
  request.version(11);
  if (data[1] % 4 < 3) request.set(http::field::authorization, "Bearer " + w.tokens[data[1] % 4]);
  request.set(http::field::content_type, "application/json");
  request.body() = body;
  request.prepare_payload();

  const Response response = w.api->Handle(request);
  w.ioc.poll();  // what the API posted to the hub (drains), so nothing piles up
  w.ioc.restart();
  const int status = response.result_int();
  if (status >= 500 && status != 503) {
    std::cerr << "status " << status << " for " << request.method_string() << " "
              << request.target() << ": " << response.body() << "\n";
    std::abort();
  }
  const auto type = response[http::field::content_type];
  if (type.starts_with("application/json")) {
    if (!IsValidUtf8(response.body())) {
      std::cerr << "invalid UTF-8 in the answer to " << request.target() << "\n";
      std::abort();
    }
    if (!nlohmann::json::accept(response.body())) {
      std::cerr << "not JSON: the answer to " << request.target() << ": " << response.body()
                << "\n";
      std::abort();
    }
  }
  return 0;
}
