#pragma once
// The alert rules on live tracks (docs/alerts.md), per (track, zone):
//  - zone_entry:      the track is inside the zone (fires once per stay);
//  - predicted_entry: outside, and at its current velocity it will be inside
//                     within `predict_horizon_s` (once per approach);
//  - loiter:          inside for longer than `loiter_s` (once per stay).
// A stay survives short exits: a track outside for less than `rearm_s` that
// comes back is the same stay (no new entry, the loiter clock keeps running),
// so a noisy track on a boundary does not flood the operator. A prediction
// re-arms once the track has been neither predicted nor inside for `rearm_s`.
// Deterministic: alerts of one update come in track order, then zone order,
// with increasing ids (the engine's own; the store assigns the API's id).
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "engine/alerts/zone.h"
#include "engine/events/events.h"

namespace skywatch::alerts {

struct AlertRules {
  double predict_horizon_s = 10;  // "will enter within T s"; 0 disables the rule
  double min_speed_mps = 0.5;     // slower tracks are not extrapolated
  double loiter_s = 30;           // "loiters longer than L s"; 0 disables the rule
  double rearm_s = 3;             // a shorter exit (or lapse in prediction) continues
  void Check() const;             // std::invalid_argument naming the field
};

class ZoneAlerter {
 public:
  explicit ZoneAlerter(AlertRules rules = {}, std::vector<Zone> zones = {});

  // Replaces the zones (each Check()ed). State of a zone that keeps its id is
  // kept only when its geometry is unchanged.
  void SetZones(std::vector<Zone> zones);
  const std::vector<Zone>& zones() const { return zones_; }
  const AlertRules& rules() const { return rules_; }

  // The alerts that the update raises. Tracks missing from the update are
  // forgotten (a track id that comes back starts afresh).
  std::vector<events::Alert> Update(const events::TrackUpdate& update);

 private:
  struct State {
    bool inside = false;        // in a stay (allowing exits shorter than rearm_s)
    double entered_t = 0;       // start of the stay
    double last_inside_t = -1;  // last update inside; < 0: never
    bool loiter_fired = false;
    bool predicted = false;  // a predicted_entry was raised for this approach
    double last_predicted_t = -1;
  };
  void Evaluate(const events::TrackState& track, std::size_t zone_index, State& state,
                std::vector<events::Alert>& out);
  events::Alert Make(const events::TrackState& track, const Zone& zone, const char* kind,
                     std::string message);

  AlertRules rules_;
  std::vector<Zone> zones_;
  std::map<std::pair<TrackId, std::string>, State> states_;  // (track, zone id)
  std::int64_t next_id_ = 1;
};

}  // namespace skywatch::alerts
