#pragma once
// The calibration wizard's routes under /api/v1/calibration (docs/server.md
// "Calibration wizard", docs/openapi.yaml): a thin JSON layer over the
// CalibrationSession, mounted into the HTTP core by serve (its Routes() go
// into ApiOptions::routes). Reading needs a viewer token, every change an
// operator (or admin) token. Bad input is 400 with {"error": ...}
// naming the field (InputError); a request that does not fit the wizard's
// state (solve before a flight, a second flight while one runs) is 409; a
// server without a session (a site that offers no calibration) answers 503.
#include <atomic>
#include <boost/beast/http/status.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "db/store.h"
#include "server/http/json_route.h"

namespace skywatch::server {

class CalibrationSession;

class CalibrationApi {
 public:
  using Reply = JsonRoute::Reply;
  using Handle = JsonRoute::Handle;
  using Route = JsonRoute;

  explicit CalibrationApi(db::Store& store) : store_(store) {}
  // The session to drive (nullptr: none). It must outlive its use: set
  // nullptr before destroying it.
  void SetSession(CalibrationSession* session) { session_ = session; }
  std::vector<Route> Routes();

 private:
  CalibrationSession& Session();  // throws NoSession (-> 503)
  db::Store& store_;
  std::atomic<CalibrationSession*> session_{nullptr};
};

}  // namespace skywatch::server
