#include "server/http/incident_api.h"

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "server/http/api.h"
#include "server/http/event_json.h"
#include "server/http/query.h"
#include "server/http/tar_writer.h"

namespace skywatch::server {

using nlohmann::json;

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Seconds of track before the first and after the last alert in the path.
constexpr double kPathMarginS = 10;

json MediaJson(const db::MediaRecord& m) {
  return {{"id", m.id},
          {"track_id", m.track_id},
          {"camera", m.camera},
          {"kind", m.kind},
          {"content_type", m.content_type},
          {"bytes", m.bytes},
          {"sha256", m.sha256},
          {"t", m.t},
          {"duration_s", m.duration_s},
          {"frames", m.frames},
          {"width", m.width},
          {"height", m.height},
          {"box", m.box},
          {"file", m.file},
          {"url", MediaUrl(m)}};
}

IncidentApi::Response Reply(const IncidentApi::Request& request, boost::beast::http::status status,
                            const json& body) {
  IncidentApi::Response response{status, request.version()};
  response.set(boost::beast::http::field::content_type, "application/json");
  response.set(boost::beast::http::field::server, "skywatch");
  response.set(boost::beast::http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = DumpJson(body);
  response.prepare_payload();
  return response;
}

IncidentApi::Response NotFound(const IncidentApi::Request& request, const std::string& what) {
  return ErrorResponse(boost::beast::http::status::not_found, "no such " + what, request.version(),
                       request.keep_alive());
}

std::optional<bool> ParseBool(const std::string& text, const std::string& key) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  throw InputError("query parameter '" + key + "': expected true or false, got '" + text + "'");
}

double ParseFinite(const std::string& text, const std::string& key) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw InputError("query parameter '" + key + "': expected a number, got '" + text + "'");
  return v;
}

}  // namespace

std::optional<ByteRange> ParseByteRange(const std::string& header, std::uint64_t size) {
  const std::string prefix = "bytes=";
  if (header.compare(0, prefix.size(), prefix) != 0 || size == 0) return std::nullopt;
  const std::string spec = header.substr(prefix.size());
  if (spec.find(',') != std::string::npos) return std::nullopt;
  const auto dash = spec.find('-');
  if (dash == std::string::npos) return std::nullopt;
  const auto number = [](const std::string& s) -> std::optional<std::uint64_t> {
    const auto id = ParseId(s);
    if (!id) return std::nullopt;
    return static_cast<std::uint64_t>(*id);
  };
  const std::string a = spec.substr(0, dash), b = spec.substr(dash + 1);
  if (a.empty()) {  // the last b bytes
    const auto n = number(b);
    if (!n || *n == 0) return std::nullopt;
    return ByteRange{*n >= size ? 0 : size - *n, size - 1};
  }
  const auto first = number(a);
  if (!first || *first >= size) return std::nullopt;
  if (b.empty()) return ByteRange{*first, size - 1};
  const auto last = number(b);
  if (!last || *last < *first) return std::nullopt;
  return ByteRange{*first, std::min(*last, size - 1)};
}

IncidentApi::Response IncidentApi::List(const Request& request, const Query& query) {
  db::IncidentFilter filter;
  for (const auto& [key, value] : query) {
    if (key == "track") {
      const auto id = ParseId(value);
      if (!id) throw InputError("query parameter 'track': expected a track id (integer)");
      filter.track_id = *id;
    } else if (key == "from") {
      filter.from = ParseFinite(value, key);
    } else if (key == "to") {
      filter.to = ParseFinite(value, key);
    } else if (key == "acknowledged") {
      filter.acknowledged = ParseBool(value, key);
    } else if (key == "limit") {
      const auto n = ParseId(value);
      if (!n || *n == 0 || *n > 10000)
        throw InputError("query parameter 'limit': expected 1..10000");
      filter.limit = static_cast<std::size_t>(*n);
    } else if (key != "access_token") {
      throw InputError("query parameter '" + key +
                       "' unknown (track, from, to, acknowledged, limit)");
    }
  }
  if (filter.from && filter.to && *filter.from > *filter.to)
    throw InputError("query: 'from' must not be after 'to'");
  json list = json::array();
  for (const auto& incident : store_.Incidents(filter))
    list.push_back(IncidentListJson(store_, incident));
  return Reply(request, boost::beast::http::status::ok, list);
}

json IncidentApi::Details(const db::IncidentRecord& incident) {
  json j = IncidentJson(incident);
  json alerts = json::array();
  for (const auto& a : store_.IncidentAlerts(incident.id)) alerts.push_back(AlertJson(a));
  j["alerts"] = std::move(alerts);
  json media = json::array();
  for (const auto& m : store_.IncidentMedia(incident.id)) media.push_back(MediaJson(m));
  j["media"] = std::move(media);
  // Each track's 3D path around the alerts and its class history (the
  // stored points; an alert's track is never thinned by retention): `tracks`
  // for every track of the incident, `path` and `class_history` the opening
  // track's (as before incidents grouped several tracks).
  json tracks = json::array();
  for (const TrackId track : incident.track_ids) {
    json path = json::array();
    json classes = json::array();
    std::string last_class;
    for (const auto& p : store_.TrackPoints(incident.first_t - kPathMarginS,
                                            incident.last_t + kPathMarginS, track, 20000)) {
      path.push_back({{"t", p.t}, {"position", p.position}});
      const std::string c = TargetClassName(p.target_class);
      if (c != last_class) {
        classes.push_back({{"t", p.t}, {"class", c}, {"class_score", p.class_score}});
        last_class = c;
      }
    }
    if (track == incident.track_id) {
      j["path"] = path;
      j["class_history"] = classes;
    }
    tracks.push_back(
        {{"track_id", track}, {"path", std::move(path)}, {"class_history", std::move(classes)}});
  }
  j["tracks"] = std::move(tracks);
  return j;
}

IncidentApi::Response IncidentApi::Get(const Request& request, const std::string& id_text,
                                       const Principal& who) {
  const auto id = ParseId(id_text);
  const auto incident = id ? store_.GetIncident(*id) : std::nullopt;
  if (!incident) return NotFound(request, "incident: " + id_text);
  json j = Details(*incident);
  // What the caller's role may do with it (the console enables its controls
  // by these; the routes check the role anyway).
  j["may_edit"] = static_cast<int>(who.role) >= static_cast<int>(Role::kOperator);
  j["may_delete"] = who.role == Role::kAdmin;
  return Reply(request, boost::beast::http::status::ok, j);
}

IncidentApi::Response IncidentApi::Media(const Request& request, const std::string& id_text,
                                         const std::string& media_text) {
  namespace http = boost::beast::http;
  const auto id = ParseId(id_text);
  const auto media_id = ParseId(media_text);
  const auto media = id && media_id ? store_.GetMedia(*media_id) : std::nullopt;
  // Only a medium of this incident, only by id: nothing outside the store.
  if (!media || media->incident_id != *id)
    return NotFound(request, "medium " + media_text + " of incident " + id_text);
  std::string data;
  try {
    data = ReadWholeFile(store_.MediaPath(*media));
  } catch (const std::exception&) {
    return ErrorResponse(http::status::gone, "medium " + media_text + ": its file is gone",
                         request.version(), request.keep_alive());
  }
  Response response{http::status::ok, request.version()};
  response.set(http::field::server, "skywatch");
  response.set(http::field::content_type, media->content_type);
  response.set(http::field::accept_ranges, "bytes");
  response.set(http::field::etag, "\"" + media->sha256 + "\"");
  response.set(http::field::cache_control, "private, max-age=3600");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  const auto range = request.find(http::field::range);
  if (range != request.end()) {
    const auto r = ParseByteRange(std::string(range->value()), data.size());
    if (!r) {
      response.result(http::status::range_not_satisfiable);
      response.set(http::field::content_range, "bytes */" + std::to_string(data.size()));
      response.prepare_payload();
      return response;
    }
    response.result(http::status::partial_content);
    response.set(http::field::content_range, "bytes " + std::to_string(r->first) + "-" +
                                                 std::to_string(r->last) + "/" +
                                                 std::to_string(data.size()));
    response.body() = data.substr(r->first, r->last - r->first + 1);
  } else {
    response.body() = std::move(data);
  }
  response.prepare_payload();
  if (request.method() == http::verb::head) response.body().clear();
  return response;
}

IncidentApi::Response IncidentApi::Export(const Request& request, const std::string& id_text,
                                          const Principal& who) {
  namespace http = boost::beast::http;
  const auto id = ParseId(id_text);
  const auto incident = id ? store_.GetIncident(*id) : std::nullopt;
  if (!incident) return NotFound(request, "incident: " + id_text);
  const double now = WallNow();
  json doc = Details(*incident);
  doc["exported_by"] = who.name;
  doc["exported_at"] = now;
  const std::string root = "incident-" + std::to_string(*id) + "/";
  TarWriter tar;
  std::vector<std::string> missing;
  for (auto& m : doc["media"]) {
    const auto media = store_.GetMedia(m["id"].get<std::int64_t>());
    std::string data;
    try {
      data = ReadWholeFile(store_.MediaPath(*media));
    } catch (const std::exception&) {
      missing.push_back(m["file"].get<std::string>());
      continue;
    }
    m["file"] = "media/" + media->file;  // relative to incident.json
    tar.Add(root + "media/" + media->file, data, static_cast<std::int64_t>(media->created_at));
  }
  if (!missing.empty()) doc["missing_files"] = missing;
  tar.Add(root + "incident.json", DumpJson(doc), static_cast<std::int64_t>(now));
  store_.MarkIncidentExported(*id, now);
  store_.Audit(who.name, "incident.export", "incident " + std::to_string(*id), now);
  Changed(*id, IncidentChange::kUpdated);
  Response response{http::status::ok, request.version()};
  response.set(http::field::server, "skywatch");
  response.set(http::field::content_type, "application/x-tar");
  response.set(http::field::content_disposition,
               "attachment; filename=\"skywatch-incident-" + std::to_string(*id) + ".tar\"");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(request.keep_alive());
  response.body() = tar.Finish();
  response.prepare_payload();
  return response;
}

IncidentApi::Response IncidentApi::Acknowledge(const Request& request, const std::string& id_text,
                                               const Principal& who) {
  namespace http = boost::beast::http;
  const auto id = ParseId(id_text);
  if (!id) return NotFound(request, "incident: " + id_text);
  const double now = WallNow();
  const auto result = store_.AcknowledgeIncident(*id, who.name, now);
  if (result == db::AckResult::kNotFound) return NotFound(request, "incident: " + id_text);
  const auto incident = store_.GetIncident(*id);
  if (result == db::AckResult::kAlreadyAcknowledged)
    return ErrorResponse(http::status::conflict,
                         "incident " + id_text + " was already acknowledged by " +
                             incident->acknowledged_by.value_or("?"),
                         request.version(), request.keep_alive());
  store_.Audit(who.name, "incident.ack", "incident " + id_text, now);
  Changed(*id, IncidentChange::kUpdated);
  if (alert_changed_) {
    // Its alerts, acknowledged with it (those acknowledged before too: the
    // stream's clients key alerts by id).
    for (const auto& alert : store_.IncidentAlerts(*id)) alert_changed_(alert);
  }
  return Reply(request, http::status::ok, IncidentJson(*incident));
}

IncidentApi::Response IncidentApi::PutNotes(const Request& request, const std::string& id_text,
                                            const Principal& who) {
  const auto id = ParseId(id_text);
  if (!id || !store_.GetIncident(*id)) return NotFound(request, "incident: " + id_text);
  const json body = ParseJson(request.body(), "request body");
  if (!body.is_object() || !body.contains("notes") || !body["notes"].is_string() ||
      body.size() != 1)
    throw InputError("request body: expected {\"notes\": \"...\"}");
  const std::string notes = body["notes"].get<std::string>();
  if (notes.size() > 20000) throw InputError("request body: notes longer than 20000 bytes");
  store_.SetIncidentNotes(*id, notes);
  store_.Audit(who.name, "incident.notes", "incident " + id_text, WallNow());
  Changed(*id, IncidentChange::kUpdated);
  return Reply(request, boost::beast::http::status::ok, IncidentJson(*store_.GetIncident(*id)));
}

IncidentApi::Response IncidentApi::Delete(const Request& request, const std::string& id_text,
                                          const Principal& who) {
  const auto id = ParseId(id_text);
  if (!id || !store_.DeleteIncident(*id)) return NotFound(request, "incident: " + id_text);
  store_.Audit(who.name, "incident.delete", "incident " + id_text, WallNow());
  Changed(*id, IncidentChange::kDeleted);
  return Reply(request, boost::beast::http::status::ok, json{{"deleted", *id}});
}

}  // namespace skywatch::server
