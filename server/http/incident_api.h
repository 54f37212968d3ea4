#pragma once
// The incidents' REST routes under /api/v1 (docs/evidence.md, docs/openapi.yaml):
//   GET    /incidents                       list, filters track, from, to, acknowledged, limit
//   GET    /incidents/{id}                  one, with its alerts, media, path, class history
//                                           and what the caller may do (may_edit, may_delete)
//   GET    /incidents/{id}/media/{id}       a medium's bytes (Range requests: 206 / 416)
//   GET    /incidents/{id}/export           one tar: incident.json + media (marks it exported)
//   POST   /incidents/{id}/ack              acknowledge (and its open alerts)
//   PUT    /incidents/{id}/notes            {"notes": "..."}
//   DELETE /incidents/{id}                  the incident and its media (admin)
// Unknown ids are 404; a medium is only ever read by its id, from the store's
// media directory under the plain name the store gave it. Every change made
// through these routes (ack, notes, export, delete) is told to `changed`
// (the server's hub: the stream's `incident` message), every alert an
// acknowledgement changed to `alert_changed` (its `alert` message).
#include <boost/beast/http.hpp>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "db/store.h"
#include "server/http/auth.h"
#include "server/http/event_json.h"

namespace skywatch::server {

class IncidentApi {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;
  using Response = boost::beast::http::response<boost::beast::http::string_body>;
  using Query = std::map<std::string, std::string>;

  using ChangeListener = std::function<void(std::int64_t id, IncidentChange change)>;
  // An alert the routes changed (acknowledging an incident acknowledges its
  // alerts): the hub's `alert` message.
  using AlertListener = std::function<void(const db::AlertRecord& alert)>;

  explicit IncidentApi(db::Store& store, ChangeListener changed = {},
                       AlertListener alert_changed = {})
      : store_(store), changed_(std::move(changed)), alert_changed_(std::move(alert_changed)) {}

  Response List(const Request& request, const Query& query);
  Response Get(const Request& request, const std::string& id, const Principal& who);
  Response Media(const Request& request, const std::string& id, const std::string& media_id);
  Response Export(const Request& request, const std::string& id, const Principal& who);
  Response Acknowledge(const Request& request, const std::string& id, const Principal& who);
  Response PutNotes(const Request& request, const std::string& id, const Principal& who);
  Response Delete(const Request& request, const std::string& id, const Principal& who);

 private:
  nlohmann::json Details(const db::IncidentRecord& incident);
  void Changed(std::int64_t id, IncidentChange change) {
    if (changed_) changed_(id, change);
  }

  db::Store& store_;
  ChangeListener changed_;
  AlertListener alert_changed_;
};

// A single "bytes=" range of a body of `size` bytes: [first, last], or
// nullopt when unsatisfiable or malformed (multiple ranges are not served).
struct ByteRange {
  std::uint64_t first = 0, last = 0;
};
std::optional<ByteRange> ParseByteRange(const std::string& header, std::uint64_t size);

}  // namespace skywatch::server
