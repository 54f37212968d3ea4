// TrackerOptions' and MotionClassOptions' checks: the first option out of
// its range throws std::invalid_argument naming it ("TrackerOptions.
// gate_chi2 must be > 0"), in the order the options are declared.
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "engine/tracking/tracker.h"

namespace skywatch {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// The range a real-valued option must be in.
enum class Range { kPositive, kNonNegative, kProbability, kUnitInterval, kAtLeastOne };
struct Bound {
  const char* field;
  double value;
  Range range;
};

// Checks each bound in order; the message names `owner` + the field.
void RequireInRange(const std::string& owner, std::initializer_list<Bound> bounds) {
  for (const Bound& b : bounds) {
    const double v = b.value;
    const std::string name = owner + b.field;
    switch (b.range) {
      case Range::kPositive:
        Require(std::isfinite(v) && v > 0, name + " must be > 0");
        break;
      case Range::kNonNegative:
        Require(std::isfinite(v) && v >= 0, name + " must be >= 0");
        break;
      case Range::kProbability:
        Require(v > 0 && v < 1, name + " must be in (0, 1)");
        break;
      case Range::kUnitInterval:
        Require(std::isfinite(v) && v > 0 && v <= 1, name + " must be in (0, 1]");
        break;
      case Range::kAtLeastOne:
        Require(std::isfinite(v) && v >= 1, name + " must be >= 1");
        break;
    }
  }
}

}  // namespace

void MotionClassOptions::Check() const {
  RequireInRange("MotionClassOptions(" + name + ").",
                 {{"max_speed_mps", max_speed_mps, Range::kPositive},
                  {"max_accel_mps2", max_accel_mps2, Range::kPositive},
                  {"accel_noise_psd", accel_noise_psd, Range::kPositive},
                  {"jerk_noise_psd", jerk_noise_psd, Range::kPositive}});
}

void TrackerOptions::Check() const {
  const std::string p = "TrackerOptions.";
  Require(!classes.empty(), p + "classes must not be empty");
  for (const auto& c : classes) c.Check();
  Require(default_class >= 0 && default_class < static_cast<int>(classes.size()),
          p + "default_class must index classes");
  RequireInRange(p, {{"gate_chi2", gate_chi2, Range::kPositive},
                     {"kinematic_sigmas", kinematic_sigmas, Range::kNonNegative},
                     {"min_point_sigma_m", min_point_sigma_m, Range::kNonNegative},
                     {"detection_probability", detection_probability, Range::kProbability},
                     {"false_point_probability", false_point_probability, Range::kProbability},
                     {"false_point_view_factor", false_point_view_factor, Range::kUnitInterval},
                     {"min_clutter_scale", min_clutter_scale, Range::kUnitInterval}});
  Require(std::isfinite(confirm_score) && std::isfinite(delete_score) && delete_score < 0 &&
              confirm_score > 0,
          p + "confirm_score must be > 0 and delete_score < 0");
  Require(confirm_window >= 1 && confirm_window <= 64, p + "confirm_window must be in [1, 64]");
  Require(confirm_hits >= 1 && confirm_hits <= confirm_window,
          p + "confirm_hits must be in [1, confirm_window]");
  RequireInRange(p, {{"max_coast_s", max_coast_s, Range::kNonNegative}});
  Require(std::isfinite(report_coast_s) && report_coast_s >= 0 && report_coast_s <= max_coast_s,
          p + "report_coast_s must be in [0, max_coast_s]");
  // A tentative track's coasting, static ghosts.
  RequireInRange(p, {{"tentative_max_coast_s", tentative_max_coast_s, Range::kNonNegative},
                     {"static_radius_m", static_radius_m, Range::kNonNegative},
                     {"static_chi2", static_chi2, Range::kPositive}});
  RequireInRange(
      p, {{"static_consistency_probability", static_consistency_probability, Range::kProbability},
          {"static_min_scatter_ratio", static_min_scatter_ratio, Range::kAtLeastOne},
          {"static_window_s", static_window_s, Range::kPositive}});
  // Ambiguity holds.
  RequireInRange(p, {{"ambiguity_margin", ambiguity_margin, Range::kNonNegative},
                     {"ambiguity_max_hold_s", ambiguity_max_hold_s, Range::kNonNegative}});
  // Single-view updates.
  RequireInRange(
      p, {{"bearing_gate_chi2", bearing_gate_chi2, Range::kPositive},
          {"bearing_max_along_ray_sigma_m", bearing_max_along_ray_sigma_m, Range::kPositive},
          {"min_bearing_sigma_rad", min_bearing_sigma_rad, Range::kNonNegative},
          {"bearing_merge_radius_rad", bearing_merge_radius_rad, Range::kNonNegative}});
  // New tracks.
  RequireInRange(p, {{"init_velocity_sigma_factor", init_velocity_sigma_factor, Range::kPositive},
                     {"init_accel_sigma_factor", init_accel_sigma_factor, Range::kPositive}});
}

}  // namespace skywatch
