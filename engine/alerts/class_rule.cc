#include "engine/alerts/class_rule.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch::alerts {

bool ClassRule::Alerts(TargetClass target_class, double class_score) const {
  if (std::find(classes.begin(), classes.end(), target_class) == classes.end()) return false;
  return target_class != TargetClass::kUnknown || class_score >= unknown_min_score;
}

void ClassRule::Check() const {
  if (classes.empty()) throw std::invalid_argument("classes must name at least one class");
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (std::count(classes.begin(), classes.end(), classes[i]) > 1)
      throw std::invalid_argument(std::string("classes: '") + TargetClassName(classes[i]) +
                                  "' given twice");
  }
  if (!std::isfinite(unknown_min_score) || unknown_min_score < 0 || unknown_min_score > 1)
    throw std::invalid_argument("unknown_min_score must be in [0, 1]");
}

}  // namespace skywatch::alerts
