#pragma once
// The incidents' REST routes under /api/v1 (docs/evidence.md, docs/openapi.yaml):
//   GET    /incidents                       list, filters track, from, to, acknowledged, limit
//   GET    /incidents/{id}                  one, with its alerts, media, path, class history
//   GET    /incidents/{id}/media/{id}       a medium's bytes (Range requests: 206 / 416)
//   GET    /incidents/{id}/export           one tar: incident.json + media (marks it exported)
//   POST   /incidents/{id}/ack              acknowledge
//   PUT    /incidents/{id}/notes            {"notes": "..."}
//   DELETE /incidents/{id}                  the incident and its media (admin)
// Unknown ids are 404; a medium is only ever read by its id, from the store's
// media directory under the plain name the store gave it.
#include <boost/beast/http.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "db/store.h"
#include "server/http/auth.h"

namespace skywatch::server {

class IncidentApi {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;
  using Response = boost::beast::http::response<boost::beast::http::string_body>;
  using Query = std::map<std::string, std::string>;

  explicit IncidentApi(db::Store& store) : store_(store) {}

  Response List(const Request& request, const Query& query);
  Response Get(const Request& request, const std::string& id);
  Response Media(const Request& request, const std::string& id, const std::string& media_id);
  Response Export(const Request& request, const std::string& id, const Principal& who);
  Response Acknowledge(const Request& request, const std::string& id, const Principal& who);
  Response PutNotes(const Request& request, const std::string& id, const Principal& who);
  Response Delete(const Request& request, const std::string& id, const Principal& who);

 private:
  nlohmann::json Details(const db::IncidentRecord& incident);

  db::Store& store_;
};

// A single "bytes=" range of a body of `size` bytes: [first, last], or
// nullopt when unsatisfiable or malformed (multiple ranges are not served).
struct ByteRange {
  std::uint64_t first = 0, last = 0;
};
std::optional<ByteRange> ParseByteRange(const std::string& header, std::uint64_t size);

}  // namespace skywatch::server
