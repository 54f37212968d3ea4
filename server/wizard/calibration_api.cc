#include "server/wizard/calibration_api.h"

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "server/wizard/calibration_boards.h"
#include "server/wizard/calibration_session.h"

namespace skywatch::server {

using nlohmann::json;
using Status = boost::beast::http::status;

namespace {

double WallNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Thrown inside a handler, answered with its status and {"error": what}.
struct Refusal : std::runtime_error {
  Refusal(Status s, const std::string& what) : std::runtime_error(what), status(s) {}
  Status status;
};

json Body(const std::string& text) {
  const json body = ParseJson(text, "request body");
  if (!body.is_object()) throw InputError("request body: expected a JSON object");
  return body;
}

std::vector<CameraId> ParseCameras(const json& body) {
  if (!body.contains("cameras") || !body["cameras"].is_array())
    throw InputError("cameras: expected an array of camera ids");
  std::vector<CameraId> ids;
  for (std::size_t i = 0; i < body["cameras"].size(); ++i) {
    const json& id = body["cameras"][i];
    if (!id.is_string() || id.get<std::string>().empty())
      throw InputError("cameras[" + std::to_string(i) + "]: expected a camera id");
    ids.push_back(id.get<std::string>());
  }
  return ids;
}

std::map<CameraId, std::string> ParseIntrinsicsFrom(const json& body) {
  std::map<CameraId, std::string> from;
  if (!body.contains("intrinsics_from") || body["intrinsics_from"].is_null()) return from;
  if (!body["intrinsics_from"].is_object())
    throw InputError("intrinsics_from: expected {camera: \"stored\" or \"chessboard\"}");
  for (const auto& [id, source] : body["intrinsics_from"].items()) {
    if (!source.is_string())
      throw InputError("intrinsics_from." + id + ": expected \"stored\" or \"chessboard\"");
    from[id] = source.get<std::string>();
  }
  return from;
}

std::string StringField(const json& body, const char* key) {
  if (!body.contains(key) || !body[key].is_string() || body[key].get<std::string>().empty())
    throw InputError(std::string(key) + ": expected a non-empty string");
  return body[key].get<std::string>();
}

std::vector<MeasuredBaseline> ParseBaselines(const json& body) {
  if (!body.contains("baselines") || !body["baselines"].is_array())
    throw InputError("baselines: expected an array of {a, b, distance_m}");
  std::vector<MeasuredBaseline> out;
  for (std::size_t i = 0; i < body["baselines"].size(); ++i) {
    const json& b = body["baselines"][i];
    const std::string where = "baselines[" + std::to_string(i) + "]";
    if (!b.is_object()) throw InputError(where + ": expected {a, b, distance_m}");
    for (const char* key : {"a", "b"}) {
      if (!b.contains(key) || !b[key].is_string() || b[key].get<std::string>().empty())
        throw InputError(where + "." + key + ": expected a camera id");
    }
    if (!b.contains("distance_m") || !b["distance_m"].is_number())
      throw InputError(where + ".distance_m: expected the measured distance in metres");
    out.push_back(
        {b["a"].get<std::string>(), b["b"].get<std::string>(), b["distance_m"].get<double>()});
  }
  return out;
}

std::int64_t VersionId(const std::string& text) {
  std::int64_t v = 0;
  if (text.empty() || text.size() > 18)
    throw InputError("layout id '" + text + "': expected a number");
  for (char c : text) {
    if (c < '0' || c > '9') throw InputError("layout id '" + text + "': expected a number");
    v = v * 10 + (c - '0');
  }
  return v;
}

// The layout to save with the site origin the operator gave (POST
// /calibration/save {"site": {"lat_deg", "lon_deg", "alt_m"}}; spec
// "Geo-referencing"), checked by the rig reader itself: its errors name the
// field ("request body: site.lat_deg: out of range (must be in [-90, 90])").
// Other keys of the rig's `site` (e.g. a name) stay.
std::string WithSiteOrigin(const std::string& rig_json, const std::string& text) {
  const json body = Body(text);
  for (const auto& [key, value] : body.items()) {
    if (key != "site") throw InputError("request body: unknown key '" + key + "'");
  }
  if (!body.contains("site")) return rig_json;
  if (!body["site"].is_object())
    throw InputError("request body: site: expected {lat_deg, lon_deg, alt_m}");
  json doc = json::parse(rig_json);
  if (!doc.contains("site") || !doc["site"].is_object()) doc["site"] = json::object();
  for (const auto& [key, value] : body["site"].items()) doc["site"][key] = value;
  const std::string out = DumpJson(doc, 2);  // as the solved rig is written
  if (!ParseRig(out, "request body").site)
    throw InputError("request body: site: expected {lat_deg, lon_deg, alt_m}");
  return out;
}

// Conflicts and refusals become their status; InputError goes on to Api (400).
CalibrationApi::Handle Guarded(CalibrationApi::Handle handle) {
  return
      [handle = std::move(handle)](const std::string& body, const std::vector<std::string>& params,
                                   const Principal& who) -> CalibrationApi::Reply {
        try {
          return handle(body, params, who);
        } catch (const SessionConflict& e) {
          return {Status::conflict, {{"error", e.what()}}};
        } catch (const Refusal& e) {
          return {e.status, {{"error", e.what()}}};
        }
      };
}

}  // namespace

CalibrationSession& CalibrationApi::Session() {
  CalibrationSession* s = session_.load();
  if (s == nullptr)
    throw Refusal(Status::service_unavailable, "this site offers no calibration wizard");
  return *s;
}

std::vector<CalibrationApi::Route> CalibrationApi::Routes() {
  using Params = const std::vector<std::string>&;
  std::vector<Route> routes;
  auto add = [&](const char* method, const char* path, Role role, Handle h) {
    routes.push_back({method, path, role, Guarded(std::move(h))});
  };
  add("GET", "/calibration", Role::kViewer, [this](const std::string&, Params, const Principal&) {
    return Reply{Status::ok, Session().State()};
  });
  add("POST", "/calibration/reset", Role::kOperator,
      [this](const std::string&, Params, const Principal&) {
        Session().Reset();
        return Reply{Status::ok, Session().State()};
      });
  add("PUT", "/calibration/cameras", Role::kOperator,
      [this](const std::string& text, Params, const Principal&) {
        const json body = Body(text);
        std::optional<Rig> intrinsics;
        if (body.contains("intrinsics") && !body["intrinsics"].is_null())
          intrinsics = ParseRig(DumpJson(body["intrinsics"]), "intrinsics");
        Session().SetCameras(ParseCameras(body), intrinsics, ParseIntrinsicsFrom(body));
        return Reply{Status::ok, Session().State()};
      });
  add("PUT", "/calibration/baselines", Role::kOperator,
      [this](const std::string& text, Params, const Principal&) {
        Session().SetBaselines(ParseBaselines(Body(text)));
        return Reply{Status::ok, Session().State()};
      });
  add("POST", "/calibration/chessboard/{id}/images", Role::kOperator,
      [this](const std::string& text, Params params, const Principal&) {
        const json body = Body(text);
        if (!body.contains("board")) throw InputError("board: expected {cols, rows, square_m}");
        const ChessboardSpec board = ParseBoard(body["board"]);
        const std::string name = StringField(body, "name");
        const std::string bytes = DecodeBase64(StringField(body, "data"));
        return Reply{Status::ok, Session().AddBoardImage(params.at(0), name, bytes, board)};
      });
  add("POST", "/calibration/chessboard/{id}/calibrate", Role::kOperator,
      [this](const std::string&, Params params, const Principal&) {
        return Reply{Status::ok, Session().CalibrateBoards(params.at(0))};
      });
  add("DELETE", "/calibration/chessboard/{id}", Role::kOperator,
      [this](const std::string&, Params params, const Principal&) {
        return Reply{Status::ok, Session().ClearBoards(params.at(0))};
      });
  add("GET", "/calibration/chessboard/{id}/demo", Role::kViewer,
      [this](const std::string&, Params params, const Principal&) {
        auto set = Session().DemoBoards(params.at(0));
        if (!set) throw Refusal(Status::not_found, "this site offers no demo chessboard images");
        return Reply{Status::ok, std::move(*set)};
      });
  add("GET", "/calibration/flight", Role::kViewer,
      [this](const std::string&, Params, const Principal&) {
        return Reply{Status::ok, Session().Flight()};
      });
  add("GET", "/calibration/flight/images", Role::kViewer,
      [this](const std::string&, Params, const Principal&) {
        return Reply{Status::ok, Session().FlightImages()};
      });
  add("POST", "/calibration/flight", Role::kOperator,
      [this](const std::string&, Params, const Principal&) {
        Session().StartFlight();
        return Reply{Status::accepted, Session().Flight()};
      });
  add("DELETE", "/calibration/flight", Role::kOperator,
      [this](const std::string&, Params, const Principal&) {
        Session().StopFlight();
        return Reply{Status::accepted, Session().Flight()};
      });
  add("POST", "/calibration/solve", Role::kOperator,
      [this](const std::string&, Params, const Principal&) {
        Session().StartSolve();
        return Reply{Status::accepted, Session().State()["solve"]};
      });
  add("GET", "/calibration/review", Role::kViewer,
      [this](const std::string&, Params, const Principal&) {
        return Reply{Status::ok, Session().Review()};
      });
  add("POST", "/calibration/save", Role::kOperator,
      [this](const std::string& text, Params, const Principal& who) {
        CalibrationSession& s = Session();
        std::string rig_json = s.RigToSave();
        if (!text.empty()) rig_json = WithSiteOrigin(rig_json, text);
        const double now = WallNow();
        const auto id = store_.AddRigVersion(rig_json, who.name + " (calibration wizard)", now);
        store_.AddCalibrationReport({0, now, "extrinsics", DumpJson(s.Review())});
        store_.Audit(who.name, "calibration.save", "layout version " + std::to_string(id), now);
        s.Saved(id);
        return Reply{Status::ok, {{"version", id}, {"active", true}}};
      });
  add("GET", "/calibration/layouts", Role::kViewer,
      [this](const std::string&, Params, const Principal&) {
        json versions = json::array();
        for (const auto& v : store_.RigVersions()) {
          std::size_t cameras = 0;
          try {
            cameras = ParseRig(v.json, "layout").cameras.size();
          } catch (const std::exception&) {
            // an unparsable stored version is listed with 0 cameras
          }
          versions.push_back({{"version", v.id},
                              {"active", v.active},
                              {"changed_by", v.changed_by},
                              {"changed_at", v.changed_at},
                              {"cameras", cameras}});
        }
        return Reply{Status::ok, versions};
      });
  auto find_version = [this](const std::string& text) {
    const std::int64_t id = VersionId(text);
    for (auto& v : store_.RigVersions()) {
      if (v.id == id) return v;
    }
    throw Refusal(Status::not_found, "no camera layout version " + text);
  };
  add("GET", "/calibration/layouts/{id}", Role::kViewer,
      [find_version](const std::string&, Params params, const Principal&) {
        const db::RigVersion v = find_version(params.at(0));
        return Reply{Status::ok,
                     {{"version", v.id},
                      {"active", v.active},
                      {"changed_by", v.changed_by},
                      {"changed_at", v.changed_at},
                      {"rig", json::parse(v.json)}}};
      });
  add("POST", "/calibration/layouts/{id}/restore", Role::kOperator,
      [this, find_version](const std::string&, Params params, const Principal& who) {
        const db::RigVersion v = find_version(params.at(0));
        const double now = WallNow();
        const auto id = store_.AddRigVersion(
            v.json, who.name + " (restored version " + std::to_string(v.id) + ")", now);
        store_.Audit(who.name, "calibration.restore",
                     "layout version " + std::to_string(v.id) + " as " + std::to_string(id), now);
        return Reply{Status::ok, {{"version", id}, {"restored_from", v.id}, {"active", true}}};
      });
  return routes;
}

}  // namespace skywatch::server
