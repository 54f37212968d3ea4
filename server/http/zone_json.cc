#include "server/http/zone_json.h"

#include <algorithm>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/core/log_line.h"
#include "engine/io/strict_json.h"

namespace skywatch::server {

using nlohmann::json;

namespace {

bool ValidId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

alerts::Point2 Xy(const json& v, const std::string& path, const std::string& source) {
  if (!v.is_array() || v.size() != 2) io::FailAt(source, path, "expected [x, y]");
  return {io::NumberAt(v[0], io::IndexPath(path, 0), source),
          io::NumberAt(v[1], io::IndexPath(path, 1), source)};
}

// "classes": a non-empty array of distinct class words.
std::vector<TargetClass> Classes(io::StrictObject& o) {
  const json& list = o.Array("classes");
  if (list.empty()) o.Fail("classes", "expected at least one of drone, bird, aircraft, unknown");
  std::vector<TargetClass> classes;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = io::IndexPath(o.ChildPath("classes"), i);
    TargetClass c = TargetClass::kUnknown;
    if (!list[i].is_string() || !ParseTargetClass(list[i].get<std::string>(), &c))
      io::FailAt(o.source(), path,
                 "expected one of \"drone\", \"bird\", \"aircraft\", \"unknown\"");
    if (std::find(classes.begin(), classes.end(), c) != classes.end())
      io::FailAt(o.source(), path, std::string("\"") + TargetClassName(c) + "\" given twice");
    classes.push_back(c);
  }
  return classes;
}

}  // namespace

alerts::Zone ParseZone(const json& value, const std::string& path, const std::string& source) {
  io::StrictObject o(value, path, &source);
  alerts::Zone zone;
  zone.id = o.String("id");
  if (!ValidId(zone.id)) {
    o.Fail("id", "expected 1 to 64 characters of A-Z a-z 0-9 _ - .");
  }
  const std::string type = o.String("type");
  if (type == "cylinder") {
    alerts::CylinderShape c;
    c.center = Xy(o.Get("center"), o.ChildPath("center"), source);
    c.radius = o.Number("radius");
    zone.shape = c;
  } else if (type == "prism") {
    alerts::PrismShape p;
    const json& polygon = o.Array("polygon");
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      p.polygon.push_back(Xy(polygon[i], io::IndexPath(o.ChildPath("polygon"), i), source));
    }
    zone.shape = std::move(p);
  } else {
    o.Fail("type", "expected \"cylinder\" or \"prism\", found \"" + type + "\"");
  }
  zone.z_min = o.Number("z_min");
  zone.z_max = o.Number("z_max");
  if (o.Has("classes")) zone.class_rule.classes = Classes(o);
  zone.class_rule.unknown_min_score =
      o.Number("unknown_min_score", zone.class_rule.unknown_min_score, 0, 1);
  o.Done();
  try {
    zone.Check();
  } catch (const std::invalid_argument& e) {  // "zone 'x': ..." names it already
    throw InputError(source + ": " + (path.empty() ? "" : path + ": ") + e.what());
  }
  return zone;
}

json ZoneJson(const alerts::Zone& zone) {
  json j = {{"id", zone.id}};
  if (const auto* c = std::get_if<alerts::CylinderShape>(&zone.shape)) {
    j["type"] = "cylinder";
    j["center"] = c->center;
    j["radius"] = c->radius;
  } else {
    j["type"] = "prism";
    j["polygon"] = std::get<alerts::PrismShape>(zone.shape).polygon;
  }
  j["z_min"] = zone.z_min;
  j["z_max"] = zone.z_max;
  json classes = json::array();
  for (TargetClass c : zone.class_rule.classes) classes.push_back(TargetClassName(c));
  j["classes"] = std::move(classes);
  j["unknown_min_score"] = zone.class_rule.unknown_min_score;
  return j;
}

alerts::AlertRules ParseAlertRules(const json& value, const std::string& path,
                                   const std::string& source) {
  io::StrictObject o(value, path, &source);
  alerts::AlertRules rules;
  constexpr double kDay = 86400;
  rules.predict_horizon_s = o.Number("predict_horizon_s", rules.predict_horizon_s, 0, 3600);
  rules.min_speed_mps = o.Number("min_speed_mps", rules.min_speed_mps, 0, 1000);
  rules.loiter_s = o.Number("loiter_s", rules.loiter_s, 0, kDay);
  rules.rearm_s = o.Number("rearm_s", rules.rearm_s, 0, 3600);
  o.Done();
  return rules;
}

std::vector<alerts::Zone> StoredZones(db::Store& store) {
  std::vector<alerts::Zone> zones;
  for (const auto& record : store.Zones()) {
    try {
      zones.push_back(ParseZone(json::parse(record.json), "", "stored zone " + record.id));
    } catch (const std::exception& e) {
      LogLine("skywatch serve: skipping a stored zone: ", e.what());
    }
  }
  return zones;
}

}  // namespace skywatch::server
