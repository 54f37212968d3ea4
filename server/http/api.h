#pragma once
// The REST API under /api/v1 (spec: "HTTP API"; docs/openapi.yaml) and the
// static console files for everything else. Transport-free: a Beast request
// in, a response out, so the same code is used by the sessions and is easy to
// reason about. Handle() never throws: bad input is a 4xx JSON error, a bug a
// 500 JSON error.
#include <boost/beast/http.hpp>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "db/store.h"
#include "engine/alerts/zone.h"
#include "engine/core/geodetic.h"
#include "engine/geo/site_frame.h"
#include "server/http/auth.h"
#include "server/http/hub.h"
#include "server/http/incident_api.h"
#include "server/http/json_route.h"
#include "server/http/metrics.h"
#include "server/http/recovery_api.h"
#include "server/http/static_files.h"

namespace skywatch::server {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

inline constexpr const char* kApiPrefix = "/api/v1";

struct RouteInfo {
  std::string method;  // "GET", "POST", ...
  std::string path;    // under /api/v1, e.g. "/alerts/{id}/ack"
  Role min_role;       // kNone: no token needed
};

struct ApiOptions {
  std::size_t history_max_points = 1000000;
  std::size_t alerts_limit = 1000;
  // Called with every stored zone after a zone is created, replaced or
  // deleted (serve hands them to the engine's alert rules).
  std::function<void(std::vector<alerts::Zone>)> zones_changed;
  // Routes mounted by the parts outside the core (the calibration wizard's,
  // server/wizard/calibration_api.h), after the core's zone routes. What a
  // handle captures must outlive the Api.
  std::vector<JsonRoute> routes;
  // The WGS84 origin of the site frame the engine's tracks are in (the
  // running rig's `site`, or the demo's c2 site): GET /tracks/geojson
  // answers 404 without one.
  std::optional<GeodeticPoint> site_origin;
};

// A JSON error response {"error": message}.
Response ErrorResponse(http::status status, const std::string& message, unsigned version = 11,
                       bool keep_alive = false);

class Api {
 public:
  Api(db::Store& store, Auth& auth, std::shared_ptr<Hub> hub, Metrics& metrics,
      StaticFiles static_files, ApiOptions options = {});

  Response Handle(const Request& request);

  // The WebSocket upgrade of GET /api/v1/stream: the caller's principal, or
  // the error response to send instead. Browsers cannot set headers on a
  // WebSocket, so `?access_token=` is accepted here (and only here).
  std::variant<Principal, Response> AuthorizeStream(const Request& request);

  std::vector<RouteInfo> Routes() const;

  // The recovery console's routes; serve hands it the engine's controller.
  RecoveryApi& recovery() { return recovery_; }

  // Prometheus text exposition (GET /metrics).
  std::string RenderMetrics();

 private:
  struct Call {
    const Request& request;
    std::map<std::string, std::string> query;
    std::vector<std::string> params;  // the {id} segments, in order
    Principal who;
  };
  using Handler = std::function<Response(Call&)>;
  struct Route {
    RouteInfo info;
    std::vector<std::string> segments;
    Handler handler;
    bool query_token = false;  // ?access_token= accepted (media for <img>/<video>)
  };

  void Add(const std::string& method, const std::string& path, Role role, Handler handler,
           bool query_token = false);
  Response Dispatch(const Request& request);
  std::variant<Principal, Response> Authorize(const Request& request, Role min_role,
                                              const std::string& query_token);
  Response Json(const Request& request, http::status status, const nlohmann::json& body);

  Response GetHealth(Call& call);
  Response GetTracks(Call& call);
  Response GetHistory(Call& call);
  Response GetTracksGeoJson(Call& call);
  Response GetSite(Call& call);
  Response GetAlerts(Call& call);
  Response AckAlert(Call& call);
  Response GetRig(Call& call);
  Response GetRigVersions(Call& call);
  Response PutRig(Call& call);
  Response GetMetrics(Call& call);
  Response GetTokens(Call& call);
  Response PostToken(Call& call);
  Response DeleteToken(Call& call);
  Response GetAudit(Call& call);
  Response GetZones(Call& call);
  Response PostZone(Call& call);
  Response PutZone(Call& call);
  Response DeleteZone(Call& call);
  void ZonesChanged();
  Response StreamWithoutUpgrade(Call& call);

  db::Store& store_;
  Auth& auth_;
  std::shared_ptr<Hub> hub_;
  Metrics& metrics_;
  StaticFiles static_files_;
  ApiOptions options_;
  std::optional<geo::SiteFrame> site_;  // from options_.site_origin
  std::vector<Route> routes_;
  RecoveryApi recovery_;
  IncidentApi incidents_;
};

}  // namespace skywatch::server
