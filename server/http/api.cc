#include "server/http/api.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "server/http/camera_image_api.h"
#include "server/http/event_json.h"
#include "server/http/geojson.h"
#include "server/http/prometheus.h"
#include "server/http/query.h"
#include "server/http/zone_json.h"

namespace skywatch::server {

using nlohmann::json;

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::stringstream in(text);
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

// "a=1&b=x%20y" -> {a: 1, b: "x y"}; InputError on a malformed escape.
std::map<std::string, std::string> ParseQuery(const std::string& query) {
  std::map<std::string, std::string> values;
  for (const auto& pair : Split(query, '&')) {
    if (pair.empty()) continue;
    const auto eq = pair.find('=');
    std::string key = pair.substr(0, eq);
    std::string value = eq == std::string::npos ? "" : pair.substr(eq + 1);
    for (auto& c : value) c = c == '+' ? ' ' : c;
    const auto decoded_key = DecodeUrlPath(key);
    const auto decoded = DecodeUrlPath(value);
    if (!decoded_key || !decoded) throw InputError("query: malformed escape in '" + pair + "'");
    RequireUtf8(*decoded_key, "query parameter name");
    RequireUtf8(*decoded, "query parameter '" + *decoded_key + "'");
    values[*decoded_key] = *decoded;
  }
  return values;
}

double ParseNumber(const std::map<std::string, std::string>& query, const std::string& key) {
  const auto it = query.find(key);
  if (it == query.end()) throw InputError("query parameter '" + key + "' is required");
  const char* begin = it->second.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (it->second.empty() || end != begin + it->second.size() || !std::isfinite(value)) {
    throw InputError("query parameter '" + key + "': expected a number, got '" + it->second + "'");
  }
  return value;
}

std::string BearerToken(const Request& request) {
  const auto it = request.find(http::field::authorization);
  if (it == request.end()) return "";
  const std::string value(it->value());
  const std::string prefix = "Bearer ";
  if (value.size() <= prefix.size() || value.compare(0, prefix.size(), prefix) != 0) return "";
  return value.substr(prefix.size());
}

json ParseBody(const Request& request) { return ParseJson(request.body(), "request body"); }

}  // namespace

Response ErrorResponse(http::status status, const std::string& message, unsigned version,
                       bool keep_alive) {
  Response response{status, version};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::server, "skywatch");
  response.keep_alive(keep_alive);
  response.body() = DumpJson(json{{"error", message}});
  response.prepare_payload();
  return response;
}

Api::Api(db::Store& store, Auth& auth, std::shared_ptr<Hub> hub, Metrics& metrics,
         StaticFiles static_files, ApiOptions options)
    : store_(store),
      auth_(auth),
      hub_(std::move(hub)),
      metrics_(metrics),
      static_files_(std::move(static_files)),
      options_(options),
      recovery_(store),
      incidents_(
          store,
          [this](std::int64_t id, IncidentChange change) { hub_->BroadcastIncident(id, change); },
          [this](const db::AlertRecord& alert) { hub_->BroadcastAlert(alert); }) {
  using std::placeholders::_1;
  if (options_.site_origin) site_.emplace(*options_.site_origin);
  Add("GET", "/health", Role::kNone, std::bind(&Api::GetHealth, this, _1));
  Add("GET", "/tracks", Role::kViewer, std::bind(&Api::GetTracks, this, _1));
  Add("GET", "/tracks/history", Role::kViewer, std::bind(&Api::GetHistory, this, _1));
  Add("GET", "/tracks/geojson", Role::kViewer, std::bind(&Api::GetTracksGeoJson, this, _1));
  Add("GET", "/site", Role::kViewer, std::bind(&Api::GetSite, this, _1));
  Add("GET", "/alerts", Role::kViewer, std::bind(&Api::GetAlerts, this, _1));
  Add("POST", "/alerts/{id}/ack", Role::kOperator, std::bind(&Api::AckAlert, this, _1));
  Add("GET", "/rig", Role::kViewer, std::bind(&Api::GetRig, this, _1));
  Add("PUT", "/rig", Role::kAdmin, std::bind(&Api::PutRig, this, _1));
  Add("GET", "/rig/versions", Role::kViewer, std::bind(&Api::GetRigVersions, this, _1));
  Add("GET", "/stream", Role::kViewer, std::bind(&Api::StreamWithoutUpgrade, this, _1));
  Add("GET", "/metrics", Role::kViewer, std::bind(&Api::GetMetrics, this, _1));
  Add("GET", "/tokens", Role::kAdmin, std::bind(&Api::GetTokens, this, _1));
  Add("POST", "/tokens", Role::kAdmin, std::bind(&Api::PostToken, this, _1));
  Add("DELETE", "/tokens/{id}", Role::kAdmin, std::bind(&Api::DeleteToken, this, _1));
  Add("GET", "/audit", Role::kAdmin, std::bind(&Api::GetAudit, this, _1));
  Add("GET", "/zones", Role::kViewer, std::bind(&Api::GetZones, this, _1));
  Add("POST", "/zones", Role::kAdmin, std::bind(&Api::PostZone, this, _1));
  Add("PUT", "/zones/{id}", Role::kAdmin, std::bind(&Api::PutZone, this, _1));
  Add("DELETE", "/zones/{id}", Role::kAdmin, std::bind(&Api::DeleteZone, this, _1));
  for (const JsonRoute& route : options_.routes) {
    Add(route.method, route.path, route.role, [this, handle = route.handle](Call& call) {
      const auto [status, body] = handle(call.request.body(), call.params, call.who);
      return Json(call.request, status, body);
    });
  }
  const auto reply = [this](Call& call, const RecoveryApi::Reply& r) {
    return Json(call.request, r.first, r.second);
  };
  Add("GET", "/recovery", Role::kViewer,
      [this, reply](Call& c) { return reply(c, recovery_.Get(c.who)); });
  Add("POST", "/recovery/arm", Role::kOperator,
      [this, reply](Call& c) { return reply(c, recovery_.Arm(c.request.body(), c.who)); });
  Add("POST", "/recovery/start", Role::kOperator,
      [this, reply](Call& c) { return reply(c, recovery_.Start(c.who)); });
  Add("POST", "/recovery/abort", Role::kOperator,
      [this, reply](Call& c) { return reply(c, recovery_.Abort(c.who)); });
  Add("GET", "/cameras/{id}/image", Role::kViewer, [this](Call& call) {
    return CameraImageResponse(call.request, *hub_, store_, metrics_, call.params.at(0));
  });
  // Incidents (docs/evidence.md). Media also take ?access_token= (an <img>
  // or <video> cannot send a header).
  Add("GET", "/incidents", Role::kViewer,
      [this](Call& c) { return incidents_.List(c.request, c.query); });
  Add("GET", "/incidents/{id}", Role::kViewer,
      [this](Call& c) { return incidents_.Get(c.request, c.params.at(0), c.who); });
  Add(
      "GET", "/incidents/{id}/media/{media_id}", Role::kViewer,
      [this](Call& c) { return incidents_.Media(c.request, c.params.at(0), c.params.at(1)); },
      true);
  Add("GET", "/incidents/{id}/export", Role::kOperator,
      [this](Call& c) { return incidents_.Export(c.request, c.params.at(0), c.who); });
  Add("POST", "/incidents/{id}/ack", Role::kOperator,
      [this](Call& c) { return incidents_.Acknowledge(c.request, c.params.at(0), c.who); });
  Add("PUT", "/incidents/{id}/notes", Role::kOperator,
      [this](Call& c) { return incidents_.PutNotes(c.request, c.params.at(0), c.who); });
  Add("DELETE", "/incidents/{id}", Role::kAdmin,
      [this](Call& c) { return incidents_.Delete(c.request, c.params.at(0), c.who); });
}

void Api::Add(const std::string& method, const std::string& path, Role role, Handler handler,
              bool query_token) {
  Route route{{method, path, role}, Split(path.substr(1), '/'), std::move(handler), query_token};
  routes_.push_back(std::move(route));
}

std::vector<RouteInfo> Api::Routes() const {
  std::vector<RouteInfo> routes;
  for (const auto& route : routes_) routes.push_back(route.info);
  return routes;
}

Response Api::Json(const Request& request, http::status status, const json& body) {
  Response response{status, request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::server, "skywatch");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = DumpJson(body);
  response.prepare_payload();
  return response;
}

Response Api::Handle(const Request& request) {
  ++metrics_.http_requests;
  Response response;
  try {
    response = Dispatch(request);
  } catch (const InputError& e) {
    response =
        ErrorResponse(http::status::bad_request, e.what(), request.version(), request.keep_alive());
  } catch (const std::exception& e) {
    response = ErrorResponse(http::status::internal_server_error,
                             std::string("internal error: ") + e.what(), request.version(),
                             request.keep_alive());
  }
  metrics_.CountStatus(static_cast<int>(response.result_int()));
  return response;
}

std::variant<Principal, Response> Api::Authorize(const Request& request, Role min_role,
                                                 const std::string& query_token) {
  if (min_role == Role::kNone) return Principal{Role::kNone, "anonymous"};
  std::string token = BearerToken(request);
  if (token.empty()) token = query_token;
  const auto who = token.empty() ? std::nullopt : auth_.Authenticate(token);
  if (!who) {
    auto response =
        ErrorResponse(http::status::unauthorized,
                      token.empty() ? "a bearer token is required" : "invalid or revoked token",
                      request.version(), request.keep_alive());
    response.set(http::field::www_authenticate, "Bearer");
    return response;
  }
  if (static_cast<int>(who->role) < static_cast<int>(min_role)) {
    return ErrorResponse(
        http::status::forbidden,
        "role " + RoleName(who->role) + " may not do this (needs " + RoleName(min_role) + ")",
        request.version(), request.keep_alive());
  }
  return *who;
}

std::variant<Principal, Response> Api::AuthorizeStream(const Request& request) {
  ++metrics_.http_requests;
  std::map<std::string, std::string> query;
  const std::string target(request.target());
  const auto q = target.find('?');
  try {
    if (q != std::string::npos) query = ParseQuery(target.substr(q + 1));
  } catch (const InputError& e) {
    return ErrorResponse(http::status::bad_request, e.what(), request.version());
  }
  auto result = Authorize(request, Role::kViewer, query["access_token"]);
  if (auto* response = std::get_if<Response>(&result)) {
    metrics_.CountStatus(static_cast<int>(response->result_int()));
  }
  return result;
}

Response Api::Dispatch(const Request& request) {
  const std::string target(request.target());
  if (target.empty() || target[0] != '/') {
    return ErrorResponse(http::status::bad_request, "request target must be an absolute path",
                         request.version(), request.keep_alive());
  }
  const auto q = target.find('?');
  const std::string path = target.substr(0, q);
  const auto decoded_path = DecodeUrlPath(path);
  if (!decoded_path) {
    return ErrorResponse(http::status::bad_request, "malformed path", request.version(),
                         request.keep_alive());
  }
  if (!IsValidUtf8(*decoded_path)) {
    return ErrorResponse(http::status::bad_request,
                         "request path: not valid UTF-8 (byte " +
                             std::to_string(FirstInvalidUtf8(*decoded_path)) + ")",
                         request.version(), request.keep_alive());
  }
  const std::string prefix = kApiPrefix;
  if (path.compare(0, prefix.size() + 1, prefix + "/") != 0 && path != prefix) {
    // The console's static files: no token (spec).
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      return ErrorResponse(http::status::method_not_allowed, "static files are read-only",
                           request.version(), request.keep_alive());
    }
    StaticFile file = static_files_.Get(path);
    Response response{static_cast<http::status>(file.status), request.version()};
    response.set(http::field::content_type, file.content_type);
    response.set(http::field::server, "skywatch");
    response.set("X-Content-Type-Options", "nosniff");
    response.keep_alive(request.keep_alive());
    response.body() = std::move(file.body);
    response.prepare_payload();
    if (request.method() == http::verb::head) response.body().clear();
    return response;
  }
  // The prefix is plain ASCII, so the decoded path starts with it too.
  const std::string rest = decoded_path->substr(prefix.size());
  const auto segments = Split(rest.empty() ? "" : rest.substr(1), '/');
  bool path_matched = false;
  for (const auto& route : routes_) {
    if (route.segments.size() != segments.size()) continue;
    std::vector<std::string> params;
    bool match = true;
    for (std::size_t i = 0; i < segments.size() && match; ++i) {
      const std::string& want = route.segments[i];
      if (want.size() > 2 && want.front() == '{' && want.back() == '}') {
        params.push_back(segments[i]);
      } else {
        match = route.segments[i] == segments[i];
      }
    }
    if (!match) continue;
    path_matched = true;
    if (std::string(request.method_string()) != route.info.method) continue;
    auto query = q == std::string::npos ? std::map<std::string, std::string>()
                                        : ParseQuery(target.substr(q + 1));
    auto who =
        Authorize(request, route.info.min_role, route.query_token ? query["access_token"] : "");
    if (auto* denied = std::get_if<Response>(&who)) return std::move(*denied);
    Call call{request, std::move(query), std::move(params), std::get<Principal>(who)};
    return route.handler(call);
  }
  if (path_matched) {
    return ErrorResponse(
        http::status::method_not_allowed,
        "method " + std::string(request.method_string()) + " not allowed on " + path,
        request.version(), request.keep_alive());
  }
  return ErrorResponse(http::status::not_found, "no such route: " + path, request.version(),
                       request.keep_alive());
}

// ---- handlers ----------------------------------------------------------------

Response Api::GetHealth(Call& call) { return Json(call.request, http::status::ok, hub_->Health()); }

Response Api::GetTracks(Call& call) {
  return Json(call.request, http::status::ok, hub_->LiveTracks());
}

Response Api::GetHistory(Call& call) {
  const double from = ParseNumber(call.query, "from");
  const double to = ParseNumber(call.query, "to");
  if (from > to) throw InputError("query: 'from' must not be after 'to'");
  std::optional<TrackId> id;
  if (call.query.count("id")) {
    const auto parsed = ParseId(call.query["id"]);
    if (!parsed) throw InputError("query parameter 'id': expected a track id (integer)");
    id = *parsed;
  }
  std::size_t limit = options_.history_max_points;
  if (call.query.count("limit")) {
    const auto parsed = ParseId(call.query["limit"]);
    if (!parsed || *parsed == 0) throw InputError("query parameter 'limit': expected >= 1");
    limit = std::min<std::size_t>(limit, static_cast<std::size_t>(*parsed));
  }
  json points = json::array();
  for (const auto& p : store_.TrackPoints(from, to, id, limit)) points.push_back(TrackPointJson(p));
  return Json(call.request, http::status::ok, points);
}

Response Api::GetTracksGeoJson(Call& call) {
  if (!site_) {
    return ErrorResponse(http::status::not_found,
                         "the site has no WGS84 origin (the rig's \"site\", docs/c2.md)",
                         call.request.version(), call.request.keep_alive());
  }
  Response response =
      Json(call.request, http::status::ok, TracksGeoJson(hub_->LiveTrackUpdate(), *site_));
  response.set(http::field::content_type, "application/geo+json");
  return response;
}

Response Api::GetSite(Call& call) {
  return Json(call.request, http::status::ok,
              {{"origin", site_ ? GeodeticJson(site_->origin()) : json(nullptr)}});
}

Response Api::GetAlerts(Call& call) {
  json alerts = json::array();
  for (const auto& a : store_.Alerts(options_.alerts_limit)) alerts.push_back(AlertJson(a));
  return Json(call.request, http::status::ok, alerts);
}

Response Api::AckAlert(Call& call) {
  const auto id = ParseId(call.params.at(0));
  if (!id) {
    return ErrorResponse(http::status::not_found, "no such alert: " + call.params.at(0),
                         call.request.version(), call.request.keep_alive());
  }
  const double now = WallNow();
  const auto result = store_.AcknowledgeAlert(*id, call.who.name, now);
  if (result == db::AckResult::kNotFound) {
    return ErrorResponse(http::status::not_found, "no such alert: " + std::to_string(*id),
                         call.request.version(), call.request.keep_alive());
  }
  const auto alert = store_.GetAlert(*id);
  if (result == db::AckResult::kAlreadyAcknowledged) {
    return ErrorResponse(http::status::conflict,
                         "alert " + std::to_string(*id) + " was already acknowledged by " +
                             alert->acknowledged_by.value_or("?"),
                         call.request.version(), call.request.keep_alive());
  }
  store_.Audit(call.who.name, "alert.ack", "alert " + std::to_string(*id), now);
  hub_->BroadcastAlert(*alert);
  // Its incident (acknowledged with its last open alert) as it is now.
  if (alert->incident_id != 0)
    hub_->BroadcastIncident(alert->incident_id, IncidentChange::kUpdated);
  return Json(call.request, http::status::ok, AlertJson(*alert));
}

Response Api::GetRig(Call& call) {
  const auto rig = store_.ActiveRig();
  if (!rig) {
    return ErrorResponse(http::status::not_found, "no camera layout stored yet (PUT /rig)",
                         call.request.version(), call.request.keep_alive());
  }
  Response response{http::status::ok, call.request.version()};
  response.set(http::field::content_type, "application/json");
  response.set(http::field::server, "skywatch");
  response.set("X-Rig-Version", std::to_string(rig->id));
  response.keep_alive(call.request.keep_alive());
  response.body() = rig->json;
  response.prepare_payload();
  return response;
}

Response Api::GetRigVersions(Call& call) {
  json versions = json::array();
  for (const auto& v : store_.RigVersions()) {
    versions.push_back({{"version", v.id},
                        {"active", v.active},
                        {"changed_by", v.changed_by},
                        {"changed_at", v.changed_at}});
  }
  return Json(call.request, http::status::ok, versions);
}

Response Api::PutRig(Call& call) {
  // The engine's own parser decides: same rules and messages as rig.json.
  const Rig rig = ParseRig(call.request.body(), "PUT /rig");
  const double now = WallNow();
  const auto id = store_.AddRigVersion(call.request.body(), call.who.name, now);
  store_.Audit(
      call.who.name, "rig.put",
      "version " + std::to_string(id) + ", " + std::to_string(rig.cameras.size()) + " cameras",
      now);
  return Json(call.request, http::status::ok,
              {{"version", id}, {"cameras", rig.cameras.size()}, {"active", true}});
}

Response Api::GetMetrics(Call& call) {
  Response response{http::status::ok, call.request.version()};
  response.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
  response.set(http::field::server, "skywatch");
  response.keep_alive(call.request.keep_alive());
  response.body() = RenderMetrics();
  response.prepare_payload();
  return response;
}

Response Api::GetTokens(Call& call) {
  json tokens = json::array();
  for (const auto& t : store_.Tokens()) {
    tokens.push_back({{"id", t.id},
                      {"role", t.role},
                      {"label", t.label},
                      {"created_at", t.created_at},
                      {"revoked", t.revoked}});
  }
  return Json(call.request, http::status::ok, tokens);
}

Response Api::PostToken(Call& call) {
  const json body = ParseBody(call.request);
  if (!body.is_object()) throw InputError("request body: expected a JSON object");
  for (const auto& [key, value] : body.items()) {
    if (key != "role" && key != "label")
      throw InputError("request body: unknown key '" + key + "'");
  }
  if (!body.contains("role") || !body["role"].is_string()) {
    throw InputError("request body: role: expected \"viewer\", \"operator\" or \"admin\"");
  }
  const auto role = ParseRole(body["role"].get<std::string>());
  if (!role) throw InputError("request body: role: expected \"viewer\", \"operator\" or \"admin\"");
  std::string label;
  if (body.contains("label")) {
    if (!body["label"].is_string()) throw InputError("request body: label: expected a string");
    label = body["label"].get<std::string>();
  }
  const double now = WallNow();
  const auto [token, id] = auth_.CreateToken(*role, label, now);
  store_.Audit(call.who.name, "token.create",
               "token " + std::to_string(id) + " role " + RoleName(*role), now);
  return Json(call.request, http::status::created,
              {{"id", id}, {"token", token}, {"role", RoleName(*role)}, {"label", label}});
}

Response Api::DeleteToken(Call& call) {
  const auto id = ParseId(call.params.at(0));
  const double now = WallNow();
  if (!id || !store_.RevokeToken(*id, now)) {
    return ErrorResponse(http::status::not_found, "no live token " + call.params.at(0),
                         call.request.version(), call.request.keep_alive());
  }
  store_.Audit(call.who.name, "token.revoke", "token " + std::to_string(*id), now);
  return Json(call.request, http::status::ok, {{"id", *id}, {"revoked", true}});
}

Response Api::GetAudit(Call& call) {
  json entries = json::array();
  for (const auto& e : store_.AuditLog(1000)) {
    entries.push_back({{"id", e.id},
                       {"at", e.at},
                       {"actor", e.actor},
                       {"action", e.action},
                       {"detail", e.detail}});
  }
  return Json(call.request, http::status::ok, entries);
}

Response Api::GetZones(Call& call) {
  json zones = json::array();
  for (const auto& zone : StoredZones(store_)) zones.push_back(ZoneJson(zone));
  return Json(call.request, http::status::ok, zones);
}

Response Api::PostZone(Call& call) {
  const alerts::Zone zone = ParseZone(ParseBody(call.request), "", "POST /zones");
  for (const auto& stored : store_.Zones()) {
    if (stored.id == zone.id) {
      return ErrorResponse(http::status::conflict,
                           "zone " + zone.id + " exists (PUT /zones/" + zone.id + " replaces it)",
                           call.request.version(), call.request.keep_alive());
    }
  }
  const double now = WallNow();
  const json body = ZoneJson(zone);
  store_.PutZone({zone.id, DumpJson(body), call.who.name, now});
  store_.Audit(call.who.name, "zone.create", "zone " + zone.id, now);
  ZonesChanged();
  return Json(call.request, http::status::created, body);
}

Response Api::PutZone(Call& call) {
  const std::string& id = call.params.at(0);
  const std::string source = "PUT /zones/" + id;
  json body = ParseBody(call.request);
  if (body.is_object() && !body.contains("id")) body["id"] = id;  // the path names it
  const alerts::Zone zone = ParseZone(body, "", source);
  if (zone.id != id) {
    throw InputError(source + ": id: \"" + zone.id + "\" differs from the path's \"" + id + "\"");
  }
  bool existed = false;
  for (const auto& stored : store_.Zones()) existed = existed || stored.id == id;
  const double now = WallNow();
  const json canonical = ZoneJson(zone);
  store_.PutZone({zone.id, DumpJson(canonical), call.who.name, now});
  store_.Audit(call.who.name, existed ? "zone.replace" : "zone.create", "zone " + zone.id, now);
  ZonesChanged();
  return Json(call.request, existed ? http::status::ok : http::status::created, canonical);
}

Response Api::DeleteZone(Call& call) {
  const std::string& id = call.params.at(0);
  if (!store_.DeleteZone(id)) {
    return ErrorResponse(http::status::not_found, "no such zone: " + id, call.request.version(),
                         call.request.keep_alive());
  }
  store_.Audit(call.who.name, "zone.delete", "zone " + id, WallNow());
  ZonesChanged();
  return Json(call.request, http::status::ok, {{"id", id}, {"deleted", true}});
}

void Api::ZonesChanged() {
  auto zones = StoredZones(store_);
  json list = json::array();
  for (const auto& zone : zones) list.push_back(ZoneJson(zone));
  hub_->BroadcastZones(list);
  if (options_.zones_changed) options_.zones_changed(std::move(zones));
}

Response Api::StreamWithoutUpgrade(Call& call) {
  return ErrorResponse(http::status::upgrade_required,
                       "GET /api/v1/stream is a WebSocket: send an Upgrade request",
                       call.request.version(), call.request.keep_alive());
}

namespace {

// A scaled-out site's edge nodes and the latency its split adds
// (docs/scale-out.md): only for an mqtt site, the others' text is unchanged.
void RenderNodeMetrics(const events::HealthUpdate& engine, PrometheusText& out) {
  std::vector<PrometheusText::Sample> up, messages, rejected, offset;
  for (const auto& n : engine.nodes) {
    up.push_back({{{"node", n.id}}, n.state == "online" ? 1.0 : 0.0});
    messages.push_back({{{"node", n.id}}, static_cast<double>(n.messages)});
    rejected.push_back({{{"node", n.id}}, static_cast<double>(n.rejected)});
    offset.push_back({{{"node", n.id}}, n.clock_offset_ms});
  }
  out.Family(
      "skywatch_node_up", "gauge",
      "edge node online (1) or not (lost, offline, clock, unknown: 0; the state is in /health)",
      up);
  out.Family("skywatch_node_messages_total", "counter", "candidate messages accepted per edge node",
             messages);
  out.Family("skywatch_node_rejected_total", "counter",
             "messages dropped per edge node (unparsable, unknown camera, clock)", rejected);
  out.Family("skywatch_node_clock_offset_ms", "gauge",
             "estimated clock offset of the edge node (its clock minus the fusion node's)", offset);
  if (!engine.split_latency) return;
  const events::SplitLatency& split = *engine.split_latency;
  out.Family("skywatch_split_latency_ms", "gauge",
             "added latency of the split per frame set: last message published -> set handed to "
             "fusion (recent sets)",
             {{{{"stat", "p50"}}, split.p50_ms},
              {{{"stat", "p99"}}, split.p99_ms},
              {{{"stat", "max"}}, split.max_ms}});
  out.Counter("skywatch_split_latency_sets_total", "frame sets whose split latency was measured",
              split.sets);
}

}  // namespace

std::string Api::RenderMetrics() {
  PrometheusText out;
  out.Counter("skywatch_http_requests_total", "HTTP requests handled", metrics_.http_requests);
  out.Family("skywatch_http_responses_total", "counter", "HTTP responses by status class",
             {{{{"code", "2xx"}}, static_cast<double>(metrics_.http_responses_2xx)},
              {{{"code", "4xx"}}, static_cast<double>(metrics_.http_responses_4xx)},
              {{{"code", "5xx"}}, static_cast<double>(metrics_.http_responses_5xx)}});
  out.Counter("skywatch_http_malformed_total", "requests rejected before routing (parse errors)",
              metrics_.http_malformed);
  out.Gauge("skywatch_ws_clients", "connected WebSocket clients",
            static_cast<double>(metrics_.ws_clients.load()));
  out.Counter("skywatch_ws_messages_sent_total", "WebSocket messages written",
              metrics_.ws_messages_sent);
  out.Counter("skywatch_ws_tracks_dropped_total",
              "tracks frames replaced by a newer one for a slow client",
              metrics_.ws_tracks_replaced);
  out.Counter("skywatch_ws_closed_slow_total", "WebSocket clients closed for staying behind",
              metrics_.ws_closed_slow);
  out.Counter("skywatch_ws_errors_total", "WebSocket sessions ended by a protocol or I/O error",
              metrics_.ws_bad_frames);
  out.Counter("skywatch_track_updates_total", "TrackUpdate events received",
              metrics_.track_updates);
  out.Counter("skywatch_health_updates_total", "HealthUpdate events received",
              metrics_.health_updates);
  out.Counter("skywatch_alerts_total", "alerts received", metrics_.alerts);
  out.Counter("skywatch_evidence_media_total", "evidence media stored", metrics_.evidence_media);
  out.Counter("skywatch_evidence_failures_total", "evidence media the store could not write",
              metrics_.evidence_failures);
  out.Counter("skywatch_events_coalesced_total", "events replaced before the server sent them",
              metrics_.events_coalesced);
  out.Counter("skywatch_candidate_updates_total", "CandidateUpdate events received",
              metrics_.candidate_updates);
  out.Counter("skywatch_camera_images_total", "camera images received from the engine",
              metrics_.camera_images);
  out.Counter("skywatch_camera_image_bytes_served_total",
              "JPEG bytes sent by GET /cameras/{id}/image", metrics_.camera_image_bytes_served);
  out.Gauge("skywatch_tracks", "live confirmed tracks",
            static_cast<double>(hub_->LiveTrackCount()));
  const auto engine = hub_->EngineHealth();
  out.Gauge("skywatch_fps", "frame sets per second through the pipeline",
            engine ? engine->fps : 0.0);
  std::vector<PrometheusText::Sample> stage_ms, camera_fps, camera_drops;
  if (engine) {
    for (const auto& s : engine->stages) {
      stage_ms.push_back({{{"stage", s.stage}, {"stat", "mean"}}, s.mean_ms});
      stage_ms.push_back({{{"stage", s.stage}, {"stat", "p99"}}, s.p99_ms});
    }
    for (const auto& c : engine->cameras) {
      camera_fps.push_back({{{"camera", c.id}}, c.fps});
      camera_drops.push_back({{{"camera", c.id}}, static_cast<double>(c.drops)});
    }
  }
  out.Family("skywatch_stage_ms", "gauge", "per-stage processing time", stage_ms);
  out.Family("skywatch_camera_fps", "gauge", "per-camera frames per second", camera_fps);
  out.Family("skywatch_camera_drops_total", "counter", "per-camera dropped frames", camera_drops);
  if (engine && !engine->nodes.empty()) RenderNodeMetrics(*engine, out);
  const auto stats = store_.Stats();
  out.Gauge("skywatch_store_queued_points", "track points waiting for the writer",
            static_cast<double>(stats.queued_points));
  out.Counter("skywatch_store_written_points_total", "track points committed",
              stats.written_points);
  out.Counter("skywatch_store_dropped_points_total", "track points that could not be stored",
              stats.dropped_points);
  out.Gauge("skywatch_store_db_bytes", "database size", static_cast<double>(stats.db_bytes));
  out.Gauge("skywatch_store_disk_free_bytes",
            "free disk space where the database lives (-1: memory)",
            static_cast<double>(stats.disk_free_bytes));
  return out.str() + hub_->MetricsSections();
}

}  // namespace skywatch::server
