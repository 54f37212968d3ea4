#include "engine/alerts/zone_alerter.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

namespace skywatch::alerts {
namespace {

bool SameGeometry(const Zone& a, const Zone& b) {
  if (a.z_min != b.z_min || a.z_max != b.z_max || a.shape.index() != b.shape.index()) return false;
  if (const auto* ca = std::get_if<CylinderShape>(&a.shape)) {
    const auto& cb = std::get<CylinderShape>(b.shape);
    return ca->center == cb.center && ca->radius == cb.radius;
  }
  return std::get<PrismShape>(a.shape).polygon == std::get<PrismShape>(b.shape).polygon;
}

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

}  // namespace

void AlertRules::Check() const {
  const auto check = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0) {
      throw std::invalid_argument(std::string("AlertRules.") + name + " must be finite and >= 0");
    }
  };
  check(predict_horizon_s, "predict_horizon_s");
  check(min_speed_mps, "min_speed_mps");
  check(loiter_s, "loiter_s");
  check(rearm_s, "rearm_s");
}

ZoneAlerter::ZoneAlerter(AlertRules rules, std::vector<Zone> zones) : rules_(rules) {
  rules_.Check();
  SetZones(std::move(zones));
}

void ZoneAlerter::SetZones(std::vector<Zone> zones) {
  std::set<std::string> ids;
  for (const Zone& z : zones) {
    z.Check();
    if (!ids.insert(z.id).second) throw std::invalid_argument("zone '" + z.id + "' given twice");
  }
  // Keep the state of zones whose geometry did not change.
  std::set<std::string> kept;
  for (const Zone& z : zones) {
    for (const Zone& old : zones_) {
      if (old.id == z.id && SameGeometry(old, z)) kept.insert(z.id);
    }
  }
  for (auto it = states_.begin(); it != states_.end();) {
    it = kept.count(it->first.second) ? std::next(it) : states_.erase(it);
  }
  zones_ = std::move(zones);
}

events::Alert ZoneAlerter::Make(const events::TrackState& track, const Zone& zone, const char* kind,
                                std::string message) {
  events::Alert alert;
  alert.id = next_id_++;
  alert.t = track.t;
  alert.kind = kind;
  alert.track_id = track.id;
  alert.zone = zone.id;
  alert.position = track.position;
  // A named class is said ("track 7 (drone 0.91) entered zone A"); an
  // unknown track's message is as before classes existed.
  std::string who = "track " + std::to_string(track.id);
  if (track.target_class != TargetClass::kUnknown)
    who += std::string(" (") + TargetClassName(track.target_class) +
           Format(" %.2f)", track.class_score);
  alert.message = who + " " + message;
  return alert;
}

void ZoneAlerter::Evaluate(const events::TrackState& track, std::size_t zone_index, State& s,
                           std::vector<events::Alert>& out) {
  const Zone& zone = zones_[zone_index];
  const double t = track.t;
  if (Contains(zone, track.position)) {
    const bool continues = s.last_inside_t >= 0 && t - s.last_inside_t <= rules_.rearm_s;
    if (!s.inside && !continues) {
      s.entered_t = t;
      s.loiter_fired = false;
      out.push_back(Make(track, zone, "zone_entry", "entered zone " + zone.id));
    }
    s.inside = true;
    s.last_inside_t = t;
    if (rules_.loiter_s > 0 && !s.loiter_fired && t - s.entered_t >= rules_.loiter_s) {
      s.loiter_fired = true;
      out.push_back(
          Make(track, zone, "loiter",
               "has been in zone " + zone.id + " for " + Format("%.1f s", t - s.entered_t)));
    }
    return;
  }
  s.inside = false;
  if (rules_.predict_horizon_s <= 0) return;
  const auto& v = track.velocity;
  const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const auto entry = speed >= rules_.min_speed_mps
                         ? EntryTime(zone, track.position, v, rules_.predict_horizon_s)
                         : std::nullopt;
  if (entry) {
    const bool recently_inside = s.last_inside_t >= 0 && t - s.last_inside_t <= rules_.rearm_s;
    if (!s.predicted && !recently_inside) {
      out.push_back(Make(track, zone, "predicted_entry",
                         "will enter zone " + zone.id + " in " + Format("%.1f s", *entry)));
    }
    s.predicted = true;
    s.last_predicted_t = t;
  } else if (s.predicted && t - s.last_predicted_t > rules_.rearm_s) {
    s.predicted = false;
  }
}

std::vector<events::Alert> ZoneAlerter::Update(const events::TrackUpdate& update) {
  std::vector<events::Alert> out;
  std::set<TrackId> live;
  for (const auto& track : update.tracks) {
    live.insert(track.id);
    for (std::size_t z = 0; z < zones_.size(); ++z) {
      // A track of a class the zone does not alert on is not looked at; it
      // counts as outside, so a drone called a bird for less than rearm_s
      // and a drone again is one stay, and after longer a new one.
      const std::pair<TrackId, std::string> key{track.id, zones_[z].id};
      if (!zones_[z].class_rule.Alerts(track.target_class, track.class_score)) {
        if (const auto it = states_.find(key); it != states_.end()) it->second.inside = false;
        continue;
      }
      Evaluate(track, z, states_[key], out);
    }
  }
  for (auto it = states_.begin(); it != states_.end();) {
    it = live.count(it->first.first) ? std::next(it) : states_.erase(it);
  }
  return out;
}

}  // namespace skywatch::alerts
