#pragma once
// Which tracks a zone alerts on, by their class (docs/alerts.md "Classes").
// By default a zone alerts on drones and on unknown tracks whose score is
// at least unknown_min_score, never on birds or aircraft. An unknown's
// score is 1 - the probability of its most likely named class, and 1 for a
// track without any class evidence (no classifier): at the default 0.5
// every unknown track alerts (a track is unknown only when no named class
// reaches 0.5), so a site without a classifier alerts as before classes
// existed; a higher value silences unknown tracks that are nearly some
// named class.
#include <vector>

#include "engine/core/target_class.h"

namespace skywatch::alerts {

struct ClassRule {
  std::vector<TargetClass> classes = {TargetClass::kDrone, TargetClass::kUnknown};
  double unknown_min_score = 0.5;

  // Does a track of this class and score raise this zone's alerts?
  bool Alerts(TargetClass target_class, double class_score) const;
  // Throws std::invalid_argument naming the field: no class, a class given
  // twice, unknown_min_score outside [0, 1].
  void Check() const;
};

}  // namespace skywatch::alerts
