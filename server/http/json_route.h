#pragma once
// A route that a part outside the HTTP core (the calibration wizard) mounts
// into the Api at start-up (ApiOptions::routes): the core matches the path,
// checks the role, turns InputError into 400 and the reply into a JSON
// response; the route sees only the body, the {id} segments and who asks.
// So the core links nothing of the parts that mount routes into it.
#include <boost/beast/http/status.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "server/http/auth.h"

namespace skywatch::server {

struct JsonRoute {
  using Reply = std::pair<boost::beast::http::status, nlohmann::json>;
  using Handle = std::function<Reply(const std::string& body,
                                     const std::vector<std::string>& params, const Principal& who)>;
  std::string method;  // "GET", "POST", ...
  std::string path;    // under /api/v1, e.g. "/calibration/solve"; "{id}" matches a segment
  Role role;           // the least role allowed (kNone: no token needed)
  Handle handle;
};

}  // namespace skywatch::server
