// A track's life: start from an unused point, score (sequential
// likelihood ratio), static ghosts, confirmation or hand-over to the coasting
// track it continues, deletion (docs/tracking.md, "Life cycle").
#include <Eigen/Cholesky>
#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/geometry/triangulation.h"
#include "engine/tracking/tracker.h"

namespace skywatch {
namespace {

int CountHits(std::uint64_t history, int window) {
  const std::uint64_t mask = window >= 64 ? ~0ULL : ((1ULL << window) - 1);
  return static_cast<int>(std::bitset<64>(history & mask).count());
}

}  // namespace

double Tracker::ExtraViewScore(int views) const {
  return -std::max(0, views - 2) * std::log(options_.false_point_view_factor);
}

double Tracker::HitScore(const Innovation& in, const LocalizedPoint& point) const {
  // ln [P_D N(nu; 0, S) V_gate / p_false(point)], V_gate = 4/3 pi gate^1.5
  // sqrt(det S): det S cancels. p_false: false_point_probability scaled by
  // the clutter in the point's cameras and by its views beyond two.
  const double clutter = std::clamp(point.clutter_scale, options_.min_clutter_scale, 1.0);
  const double log_false =
      std::log(options_.false_point_probability * clutter) - ExtraViewScore(point.NumViews());
  const double log_gate_volume = std::log(4.0 / 3.0 * M_PI) + 1.5 * std::log(options_.gate_chi2);
  return std::log(options_.detection_probability) - 1.5 * std::log(2.0 * M_PI) + log_gate_volume -
         0.5 * in.mahalanobis2 - log_false;
}

void Tracker::StartTentativeTracks(const std::vector<LocalizedPoint>& points,
                                   const std::vector<Eigen::Matrix3d>& R,
                                   const std::vector<char>& used,
                                   const std::vector<int>& established, std::vector<char>* drop) {
  // A point in an established track's gate is a duplicate of a tracked
  // target.
  const int num_points = static_cast<int>(points.size());
  for (int j = 0; j < num_points; ++j) {
    if (used[j]) continue;
    bool duplicate = false;
    for (int i : established) {
      const Innovation in =
          ComputeInnovation(tracks_[i].current, points[j].position_in_world, R[j]);
      if (in.valid && in.mahalanobis2 <= options_.gate_chi2) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    const auto& cls = options_.classes[options_.default_class];
    Track t;
    t.class_index = options_.default_class;
    t.posterior = InitialState(options_.motion_model, points[j].position_in_world, R[j],
                               options_.init_velocity_sigma_factor * cls.max_speed_mps,
                               options_.init_accel_sigma_factor * cls.max_accel_mps2);
    t.current = t.posterior;
    t.update_time = time_;
    t.support_time = time_;
    t.point_time = time_;
    t.birth_time = time_;
    t.hit_history = 1;
    t.num_updates = 1;
    t.anchor = points[j].position_in_world;
    t.anchor_covariance = R[j];
    t.has_moved = !options_.suppress_static;
    t.assigned_point = j;
    // The first point's evidence beyond two views (docs/tracking.md).
    t.score = ExtraViewScore(points[j].NumViews());
    tracks_.push_back(t);
    drop->push_back(0);
    ++stats_.tracks_started;
  }
}

void Tracker::AdvanceLifeCycle(std::vector<char>* drop) {
  std::vector<char>& dropped = *drop;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    Track& t = tracks_[i];
    if (dropped[i]) continue;
    const double since_update = NsToSeconds(time_ - t.update_time);
    const double age = NsToSeconds(time_ - t.birth_time);
    if (t.status == TrackStatus::kTentative) {
      const bool by_score = options_.confirmation == TrackerOptions::Confirmation::kScore;
      if (since_update > options_.tentative_max_coast_s ||
          (by_score && t.score < options_.delete_score)) {
        dropped[i] = 1;
      } else if (!t.has_moved && age >= options_.static_window_s) {
        t.status = TrackStatus::kStatic;
        ++stats_.static_ghosts;
      } else if (t.has_moved && (by_score ? t.score >= options_.confirm_score
                                          : CountHits(t.hit_history, options_.confirm_window) >=
                                                options_.confirm_hits)) {
        if (t.id < 0 && ContinueCoastingTrack(t, dropped)) {
          dropped[i] = 1;  // handed to the coasting track it continues
          continue;
        }
        t.status = TrackStatus::kConfirmed;
        if (t.id < 0) t.id = next_id_++;
        ++stats_.tracks_confirmed;
      }
    } else {
      if (since_update > options_.max_coast_s) {
        dropped[i] = 1;
      } else if (t.status == TrackStatus::kStatic && t.has_moved) {
        t.status = TrackStatus::kTentative;  // it moves after all
      }
    }
  }
}

bool Tracker::Moved(Track* t, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) const {
  // (a) Displacement of the filtered position from the first point.
  const Eigen::Vector3d d = t->current.x.head<3>() - t->anchor;
  const Eigen::Matrix3d C = t->anchor_covariance + t->current.P.topLeftCorner<3, 3>();
  if (d.norm() > options_.static_radius_m && d.dot(C.ldlt().solve(d)) > options_.static_chi2)
    return true;
  // (b) Scatter about the weighted mean: chi-square with 3 (n - 1) dof for
  // points of one fixed source.
  if (t->scatter_count > 0 && NsToSeconds(time_ - t->scatter_start) > options_.static_window_s) {
    t->scatter_information.setZero();   // a new window: slow drifts of the
    t->scatter_weighted_sum.setZero();  // calibration do not add up
    t->scatter_quadratic = 0.0;
    t->scatter_count = 0;
  }
  if (t->scatter_count == 0) t->scatter_start = time_;
  const Eigen::Matrix3d W = R.inverse();
  const Eigen::Vector3d e = z - t->anchor;
  t->scatter_information += W;
  t->scatter_weighted_sum += W * e;
  t->scatter_quadratic += e.dot(W * e);
  ++t->scatter_count;
  if (t->scatter_count < 2) return false;
  const double chi2 =
      t->scatter_quadratic -
      t->scatter_weighted_sum.dot(t->scatter_information.ldlt().solve(t->scatter_weighted_sum));
  const int dof = 3 * (t->scatter_count - 1);
  return chi2 > options_.static_min_scatter_ratio * dof &&
         chi2 > ChiSquareQuantile(options_.static_consistency_probability, dof);
}

bool Tracker::ContinueCoastingTrack(const Track& tentative, const std::vector<char>& dropped) {
  // A track confirmed near a confirmed one that is coasting is most likely
  // that UAV back after a miss whose point fell outside the coasting
  // track's gate (e.g. after a clutter point or, at a crossing, the merged
  // blob of two UAVs pulled it off): the coasting track takes the new
  // estimate and keeps its id. Candidates: the coasting tracks that could
  // have flown to it (KinematicallyReachable: maximum speed and
  // acceleration), or whose gate holds it; the closest (Mahalanobis) wins.
  // A UAV does not appear in mid-air beside a lost one, so within reach is
  // enough: with the gate alone, the pulled-off track kept coasting beside
  // its UAV's new track, reported twice and under a new id
  // (docs/tracking.md, "Continuation").
  const Eigen::Vector3d p = tentative.current.x.head<3>();
  const Eigen::Matrix3d P = tentative.current.P.topLeftCorner<3, 3>();
  Track* best = nullptr;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& c = tracks_[i];
    if (dropped[i] || c.status != TrackStatus::kConfirmed || c.assigned_point >= 0 ||
        c.point_time >= time_ || NsToSeconds(time_ - c.update_time) > options_.max_coast_s)
      continue;
    auto distance2 = [&](const KinematicState& predicted) {
      const Eigen::Vector3d d = p - predicted.x.head<3>();
      const Eigen::Matrix3d C = P + predicted.P.topLeftCorner<3, 3>();
      return d.dot(C.ldlt().solve(d));
    };
    double d2 = distance2(c.current);
    const bool reachable = KinematicallyReachable(c, p, P);
    if (!reachable) d2 = std::numeric_limits<double>::infinity();
    if (c.reacquiring)  // the re-acquiring point may have been a false one
      d2 = std::min(d2, distance2(PredictState(options_.motion_model, c.before_reacquisition,
                                               NsToSeconds(time_ - c.before_reacquisition_time),
                                               NoisePsd(c.class_index))));
    if ((reachable || d2 <= options_.gate_chi2) && d2 <= best_d2) {
      best_d2 = d2;
      best = &c;
    }
  }
  if (best == nullptr) return false;
  best->posterior = tentative.posterior;
  best->current = tentative.current;
  best->update_time = tentative.update_time;
  best->support_time = tentative.support_time;
  best->point_time = tentative.point_time;
  best->bearing_update = false;
  best->bearing_views.clear();
  best->bearing_ray.setZero();
  best->hit_history = tentative.hit_history;
  best->num_updates += tentative.num_updates;
  best->assigned_point = tentative.assigned_point;
  best->has_moved = true;
  best->reacquiring = false;
  ++stats_.tracks_continued;
  return true;
}

}  // namespace skywatch
