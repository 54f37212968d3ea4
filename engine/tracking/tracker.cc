#include "engine/tracking/tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <bitset>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/geometry/assignment.h"
#include "engine/geometry/triangulation.h"

namespace skywatch {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

constexpr size_t kMaxAmbiguityClusterTracks = 8;

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

int CountHits(std::uint64_t history, int window) {
  const std::uint64_t mask = window >= 64 ? ~0ULL : ((1ULL << window) - 1);
  return static_cast<int>(std::bitset<64>(history & mask).count());
}

// Disjoint sets over tracks and points, to split the gated pairs into
// independent clusters (each solved by its own small assignment).
struct DisjointSets {
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void Union(int a, int b) { parent[Find(a)] = Find(b); }
  std::vector<int> parent;
};

}  // namespace

void MotionClassOptions::Check() const {
  const std::string p = "MotionClassOptions(" + name + ").";
  Require(std::isfinite(max_speed_mps) && max_speed_mps > 0, p + "max_speed_mps must be > 0");
  Require(std::isfinite(max_accel_mps2) && max_accel_mps2 > 0, p + "max_accel_mps2 must be > 0");
  Require(std::isfinite(accel_noise_psd) && accel_noise_psd > 0, p + "accel_noise_psd must be > 0");
  Require(std::isfinite(jerk_noise_psd) && jerk_noise_psd > 0, p + "jerk_noise_psd must be > 0");
}

void TrackerOptions::Check() const {
  const std::string p = "TrackerOptions.";
  Require(!classes.empty(), p + "classes must not be empty");
  for (const auto& c : classes) c.Check();
  Require(default_class >= 0 && default_class < static_cast<int>(classes.size()),
          p + "default_class must index classes");
  Require(std::isfinite(gate_chi2) && gate_chi2 > 0, p + "gate_chi2 must be > 0");
  Require(std::isfinite(kinematic_sigmas) && kinematic_sigmas >= 0,
          p + "kinematic_sigmas must be >= 0");
  Require(std::isfinite(min_point_sigma_m) && min_point_sigma_m >= 0,
          p + "min_point_sigma_m must be >= 0");
  Require(detection_probability > 0 && detection_probability < 1,
          p + "detection_probability must be in (0, 1)");
  Require(false_point_probability > 0 && false_point_probability < 1,
          p + "false_point_probability must be in (0, 1)");
  Require(std::isfinite(false_point_view_factor) && false_point_view_factor > 0 &&
              false_point_view_factor <= 1,
          p + "false_point_view_factor must be in (0, 1]");
  Require(std::isfinite(confirm_score) && std::isfinite(delete_score) && delete_score < 0 &&
              confirm_score > 0,
          p + "confirm_score must be > 0 and delete_score < 0");
  Require(confirm_window >= 1 && confirm_window <= 64, p + "confirm_window must be in [1, 64]");
  Require(confirm_hits >= 1 && confirm_hits <= confirm_window,
          p + "confirm_hits must be in [1, confirm_window]");
  Require(std::isfinite(max_coast_s) && max_coast_s >= 0, p + "max_coast_s must be >= 0");
  Require(std::isfinite(report_coast_s) && report_coast_s >= 0 && report_coast_s <= max_coast_s,
          p + "report_coast_s must be in [0, max_coast_s]");
  Require(std::isfinite(tentative_max_coast_s) && tentative_max_coast_s >= 0,
          p + "tentative_max_coast_s must be >= 0");
  Require(std::isfinite(static_radius_m) && static_radius_m >= 0,
          p + "static_radius_m must be >= 0");
  Require(std::isfinite(static_chi2) && static_chi2 > 0, p + "static_chi2 must be > 0");
  Require(static_consistency_probability > 0 && static_consistency_probability < 1,
          p + "static_consistency_probability must be in (0, 1)");
  Require(std::isfinite(static_min_scatter_ratio) && static_min_scatter_ratio >= 1,
          p + "static_min_scatter_ratio must be >= 1");
  Require(std::isfinite(static_window_s) && static_window_s > 0, p + "static_window_s must be > 0");
  Require(std::isfinite(ambiguity_margin) && ambiguity_margin >= 0,
          p + "ambiguity_margin must be >= 0");
  Require(std::isfinite(ambiguity_max_hold_s) && ambiguity_max_hold_s >= 0,
          p + "ambiguity_max_hold_s must be >= 0");
  Require(std::isfinite(bearing_gate_chi2) && bearing_gate_chi2 > 0,
          p + "bearing_gate_chi2 must be > 0");
  Require(std::isfinite(bearing_max_along_ray_sigma_m) && bearing_max_along_ray_sigma_m > 0,
          p + "bearing_max_along_ray_sigma_m must be > 0");
  Require(std::isfinite(min_bearing_sigma_rad) && min_bearing_sigma_rad >= 0,
          p + "min_bearing_sigma_rad must be >= 0");
  Require(std::isfinite(bearing_merge_radius_rad) && bearing_merge_radius_rad >= 0,
          p + "bearing_merge_radius_rad must be >= 0");
  Require(std::isfinite(init_velocity_sigma_factor) && init_velocity_sigma_factor > 0,
          p + "init_velocity_sigma_factor must be > 0");
  Require(std::isfinite(init_accel_sigma_factor) && init_accel_sigma_factor > 0,
          p + "init_accel_sigma_factor must be > 0");
}

const char* TrackStatusName(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative:
      return "tentative";
    case TrackStatus::kConfirmed:
      return "confirmed";
    case TrackStatus::kCoasting:
      return "coasting";
    case TrackStatus::kStatic:
      return "static";
  }
  return "unknown";
}

TrackRow ToTrackRow(const TrackState& s) {
  TrackRow row;
  row.frame = s.frame;
  row.t = NsToSeconds(s.time);
  row.track_id = s.id;
  row.x = s.position.x();
  row.y = s.position.y();
  row.z = s.position.z();
  row.vx = s.velocity.x();
  row.vy = s.velocity.y();
  row.vz = s.velocity.z();
  return row;
}

Tracker::Tracker(TrackerOptions options) : options_(std::move(options)) { options_.Check(); }

double Tracker::ExtraViewScore(int views) const {
  return -std::max(0, views - 2) * std::log(options_.false_point_view_factor);
}

double Tracker::HitScore(const Innovation& in, int views) const {
  // ln [P_D N(nu; 0, S) V_gate / p_false(views)], V_gate = 4/3 pi gate^1.5
  // sqrt(det S): det S cancels.
  const double log_false = std::log(options_.false_point_probability) - ExtraViewScore(views);
  const double log_gate_volume = std::log(4.0 / 3.0 * M_PI) + 1.5 * std::log(options_.gate_chi2);
  return std::log(options_.detection_probability) - 1.5 * std::log(2.0 * M_PI) + log_gate_volume -
         0.5 * in.mahalanobis2 - log_false;
}

double Tracker::NoisePsd(int class_index) const {
  const auto& c = options_.classes[class_index];
  return options_.motion_model == MotionModel::kConstantAcceleration ? c.jerk_noise_psd
                                                                     : c.accel_noise_psd;
}

bool Tracker::KinematicallyReachable(const Track& track, const Eigen::Vector3d& z,
                                     const Eigen::Matrix3d& R) const {
  const auto& cls = options_.classes[track.class_index];
  const double dt = NsToSeconds(time_ - track.update_time);
  const double k = options_.kinematic_sigmas;
  // Maximum speed: the point must be reachable from the last estimate.
  const double last_sigma = std::sqrt(track.posterior.P.topLeftCorner<3, 3>().trace() + R.trace());
  const double moved = (z - track.posterior.x.head<3>()).norm();
  if (moved > cls.max_speed_mps * dt + k * last_sigma) return false;
  // Maximum acceleration: the deviation from the motion model's prediction
  // is bounded by what the acceleration limit allows plus the propagated
  // uncertainty of the previous estimate (no process noise in it).
  const double accel_term = options_.motion_model == MotionModel::kConstantAcceleration
                                ? cls.max_accel_mps2 * dt * dt
                                : 0.5 * cls.max_accel_mps2 * dt * dt;
  const double deviation = (z - track.current.x.head<3>()).norm();
  return deviation <= accel_term + k * std::sqrt(track.deterministic_position_var + R.trace());
}

bool Tracker::Ambiguous(const Eigen::MatrixXd& cost, const AssignmentResult& best, int row) const {
  if (options_.ambiguity_margin <= 0.0) return false;
  // The best joint assignment in which this track does not get its point:
  // if it explains the data almost as well (same number of pairs, negative
  // log-likelihood within the margin), the choice is a coin toss.
  Eigen::MatrixXd alternative = cost;
  alternative(row, best.row_to_col[row]) = std::numeric_limits<double>::infinity();
  const AssignmentResult other = SolveAssignment(alternative);
  return other.NumAssigned() == best.NumAssigned() &&
         other.total_cost - best.total_cost < options_.ambiguity_margin;
}

void Tracker::Associate(const std::vector<int>& track_indices,
                        const std::vector<LocalizedPoint>& points,
                        const std::vector<Eigen::Matrix3d>& point_covariances,
                        bool resolve_ambiguity, std::vector<char>* point_used) {
  struct Pair {
    int track;  // index into track_indices
    int point;
    double cost;
  };
  std::vector<Pair> pairs;
  const int num_tracks = static_cast<int>(track_indices.size());
  const int num_points = static_cast<int>(points.size());
  for (int a = 0; a < num_tracks; ++a) {
    Track& track = tracks_[track_indices[a]];
    const Eigen::Vector3d p = track.current.x.head<3>();
    const double track_var = track.current.P.topLeftCorner<3, 3>().trace();
    for (int j = 0; j < num_points; ++j) {
      if ((*point_used)[j]) continue;
      const Eigen::Matrix3d& R = point_covariances[j];
      const Eigen::Vector3d& z = points[j].position_in_world;
      // Cheap bound first: d^2 >= |y|^2 / trace(S).
      if ((z - p).squaredNorm() > options_.gate_chi2 * (track_var + R.trace())) continue;
      const Innovation in = ComputeInnovation(track.current, z, R);
      if (!in.valid || in.mahalanobis2 > options_.gate_chi2) continue;
      if (!KinematicallyReachable(track, z, R)) {
        ++stats_.kinematic_rejections;
        continue;
      }
      // Negative log-likelihood (up to a constant): a diffuse track does not
      // win a point from a precise one just because its gate is wider.
      pairs.push_back({a, j, in.mahalanobis2 + in.log_det_S});
    }
  }
  if (pairs.empty()) return;
  std::vector<int> tracks_gating(num_points, 0);
  for (const Pair& pr : pairs) ++tracks_gating[pr.point];

  // Clusters of tracks and points linked by gated pairs.
  DisjointSets sets(num_tracks + num_points);
  for (const Pair& pr : pairs) sets.Union(pr.track, num_tracks + pr.point);
  std::vector<std::vector<int>> cluster_pairs(num_tracks + num_points);
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i)
    cluster_pairs[sets.Find(pairs[i].track)].push_back(i);

  auto assign = [&](int a, int j) {
    Track& track = tracks_[track_indices[a]];
    track.assigned_point = j;
    (*point_used)[j] = 1;
  };
  for (const auto& members : cluster_pairs) {
    if (members.empty()) continue;
    if (members.size() == 1) {
      assign(pairs[members[0]].track, pairs[members[0]].point);
      continue;
    }
    std::vector<int> rows, cols;
    for (int i : members) {
      rows.push_back(pairs[i].track);
      cols.push_back(pairs[i].point);
    }
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    Eigen::MatrixXd cost =
        Eigen::MatrixXd::Constant(static_cast<int>(rows.size()), static_cast<int>(cols.size()),
                                  std::numeric_limits<double>::infinity());
    for (int i : members) {
      const int r = static_cast<int>(std::lower_bound(rows.begin(), rows.end(), pairs[i].track) -
                                     rows.begin());
      const int c = static_cast<int>(std::lower_bound(cols.begin(), cols.end(), pairs[i].point) -
                                     cols.begin());
      cost(r, c) = pairs[i].cost;
    }
    // Every gated pair is preferred to leaving a track unassigned
    // (maximum cardinality first, then minimum total cost).
    const AssignmentResult result = SolveAssignment(cost);
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      const int c = result.row_to_col[r];
      if (c < 0) continue;
      // A point in the gates of several tracks when the cluster has fewer
      // points than tracks is most likely two close UAVs seen as one
      // (merged): updating one track with it would drag it between them.
      const bool merged = rows.size() > cols.size() && tracks_gating[cols[c]] >= 2;
      const Track& track = tracks_[track_indices[rows[r]]];
      // (The alternative-assignment test costs one solve per track: only
      // for small clusters, which is what crossings are.)
      const bool small = rows.size() <= kMaxAmbiguityClusterTracks;
      if (resolve_ambiguity && (merged || (small && Ambiguous(cost, result, r))) &&
          NsToSeconds(time_ - track.update_time) < options_.ambiguity_max_hold_s) {
        // Hold the track on its prediction rather than risk a swap; the
        // point is spent (it belongs to one of these tracks).
        // The point supports every track whose gate holds it and whose own
        // hold has not expired: the target is still there (docs/tracking.md).
        (*point_used)[cols[c]] = 1;
        for (int r2 = 0; r2 < static_cast<int>(rows.size()); ++r2) {
          Track& other = tracks_[track_indices[rows[r2]]];
          if (std::isfinite(cost(r2, c)) &&
              NsToSeconds(time_ - other.update_time) < options_.ambiguity_max_hold_s)
            other.held = true;
        }
        ++stats_.ambiguous_holds;
        continue;
      }
      assign(rows[r], cols[c]);
    }
  }
}

std::vector<TrackState> Tracker::Update(FrameIndex frame, TimeNs time,
                                        const std::vector<LocalizedPoint>& points,
                                        const std::vector<BearingObservation>& bearings) {
  if (started_ && time < time_)
    throw std::invalid_argument("Tracker::Update: time " + std::to_string(time) +
                                " ns is before the previous frame's " + std::to_string(time_));
  started_ = true;
  frame_ = frame;
  time_ = time;
  ++stats_.frames;
  stats_.points += static_cast<std::int64_t>(points.size());

  // Point covariances: symmetrised, floored, checked positive definite.
  const int num_points = static_cast<int>(points.size());
  std::vector<Eigen::Matrix3d> R(num_points);
  std::vector<char> used(num_points, 0);
  const double floor_var = options_.min_point_sigma_m * options_.min_point_sigma_m;
  for (int j = 0; j < num_points; ++j) {
    const auto& pt = points[j];
    R[j] =
        0.5 * (pt.covariance + pt.covariance.transpose()) + floor_var * Eigen::Matrix3d::Identity();
    const bool ok = Finite(pt.position_in_world) && R[j].allFinite() &&
                    Eigen::LLT<Eigen::Matrix3d>(R[j]).info() == Eigen::Success;
    if (!ok) {
      used[j] = 1;  // never assigned, never seeds a track
      ++stats_.rejected_points;
    }
  }

  // Predict every track to this frame.
  for (Track& t : tracks_) {
    const double dt = NsToSeconds(time - t.update_time);
    const double psd = NoisePsd(t.class_index);
    t.current = PredictState(options_.motion_model, t.posterior, dt, psd);
    // F P F^T alone: the predicted covariance minus what the noise added.
    t.deterministic_position_var =
        std::max(0.0, t.current.P.topLeftCorner<3, 3>().trace() -
                          3.0 * ProcessNoisePositionVariance(options_.motion_model, dt, psd));
    t.assigned_point = -1;
    t.held = false;
    t.bearing_update = false;
    t.hit_history <<= 1;
  }

  // Cascade: established tracks (confirmed and static) first, then the
  // tentative ones on the points left; clutter-born candidates never take a
  // point from an established track.
  std::vector<int> established, tentative;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    (tracks_[i].status == TrackStatus::kTentative ? tentative : established).push_back(i);
  Associate(established, points, R, /*resolve_ambiguity=*/true, &used);
  Associate(tentative, points, R, /*resolve_ambiguity=*/false, &used);
  const std::vector<char> ambiguous = AmbiguousTentativeHits(tentative, points, R);

  // Kalman updates and motion constraints.
  std::vector<char> drop(tracks_.size(), 0);
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    Track& t = tracks_[i];
    if (t.assigned_point < 0) {
      if (t.held) {
        t.support_time = time;
        t.bearing_ray.setZero();
      }
      t.score += std::log1p(-options_.detection_probability);
      continue;
    }
    const auto& z = points[t.assigned_point].position_in_world;
    const Innovation in = ComputeInnovation(t.current, z, R[t.assigned_point]);
    // A point a tentative track shares with another, or chose among several,
    // updates it but is no evidence that it is a target.
    if (!ambiguous[i]) t.score += HitScore(in, points[t.assigned_point].NumViews());
    if (t.status != TrackStatus::kTentative &&
        NsToSeconds(time - t.point_time) > options_.report_coast_s) {
      t.before_reacquisition = t.posterior;
      t.before_reacquisition_time = t.update_time;
      t.reacquiring = true;
    } else if ((t.hit_history & 7) == 6) {
      t.reacquiring = false;  // this is the third update in a row
    }
    t.current = UpdateState(t.current, in);
    t.posterior = t.current;
    t.update_time = time;
    t.support_time = time;
    t.point_time = time;
    t.bearing_ray.setZero();
    t.hit_history |= 1;
    ++t.num_updates;
    ++stats_.assigned_points;

    const auto& cls = options_.classes[t.class_index];
    const Eigen::Vector3d v = t.current.x.segment<3>(3);
    const double speed = v.norm();
    if (speed > cls.max_speed_mps) {
      const Eigen::Vector3d dir = v / speed;
      const double sigma = std::sqrt(std::max(0.0, dir.dot(t.current.P.block<3, 3>(3, 3) * dir)));
      if (t.status == TrackStatus::kTentative) {
        if (speed - options_.kinematic_sigmas * sigma > cls.max_speed_mps) {
          drop[i] = 1;  // false target: faster than this class can fly
          ++stats_.false_targets;
          continue;
        }
      } else {
        HoldSpeedLimit(&t);
      }
    }
    if (!t.has_moved) t.has_moved = Moved(&t, z, R[t.assigned_point]);
  }
  UpdateWithBearings(bearings, points);

  // New tentative tracks from the points nobody took, unless the point lies
  // in an established track's gate (a duplicate of a tracked target).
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
    t.update_time = time;
    t.support_time = time;
    t.point_time = time;
    t.birth_time = time;
    t.hit_history = 1;
    t.num_updates = 1;
    t.anchor = points[j].position_in_world;
    t.anchor_covariance = R[j];
    t.has_moved = !options_.suppress_static;
    t.assigned_point = j;
    // The first point's evidence beyond two views (docs/tracking.md).
    t.score = ExtraViewScore(points[j].NumViews());
    tracks_.push_back(t);
    drop.push_back(0);
    ++stats_.tracks_started;
  }

  // Life cycle.
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    Track& t = tracks_[i];
    if (drop[i]) continue;
    const double since_update = NsToSeconds(time - t.update_time);
    const double age = NsToSeconds(time - t.birth_time);
    if (t.status == TrackStatus::kTentative) {
      const bool by_score = options_.confirmation == TrackerOptions::Confirmation::kScore;
      if (since_update > options_.tentative_max_coast_s ||
          (by_score && t.score < options_.delete_score)) {
        drop[i] = 1;
      } else if (!t.has_moved && age >= options_.static_window_s) {
        t.status = TrackStatus::kStatic;
        ++stats_.static_ghosts;
      } else if (t.has_moved && (by_score ? t.score >= options_.confirm_score
                                          : CountHits(t.hit_history, options_.confirm_window) >=
                                                options_.confirm_hits)) {
        if (t.id < 0 && ContinueCoastingTrack(t, drop)) {
          drop[i] = 1;  // handed to the coasting track it continues
          continue;
        }
        t.status = TrackStatus::kConfirmed;
        if (t.id < 0) t.id = next_id_++;
        ++stats_.tracks_confirmed;
      }
    } else {
      if (since_update > options_.max_coast_s) {
        drop[i] = 1;
      } else if (t.status == TrackStatus::kStatic && t.has_moved) {
        t.status = TrackStatus::kTentative;  // it moves after all
      }
    }
  }
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    if (!drop[i]) kept.push_back(std::move(tracks_[i]));
  tracks_.swap(kept);

  std::vector<TrackState> reported;
  for (const Track& t : tracks_) {
    if (t.status != TrackStatus::kConfirmed) continue;
    if (NsToSeconds(time - t.support_time) > options_.report_coast_s) continue;
    const Eigen::Vector3d& ray = t.bearing_ray;
    if (ray.squaredNorm() > 0 &&
        ray.dot(t.current.P.topLeftCorner<3, 3>() * ray) >
            options_.bearing_max_along_ray_sigma_m * options_.bearing_max_along_ray_sigma_m)
      continue;  // its range is no longer known (docs/tracking.md)
    reported.push_back(Report(t));
  }
  std::sort(reported.begin(), reported.end(),
            [](const TrackState& a, const TrackState& b) { return a.id < b.id; });
  return reported;
}

std::vector<char> Tracker::AmbiguousTentativeHits(const std::vector<int>& tentative,
                                                  const std::vector<LocalizedPoint>& points,
                                                  const std::vector<Eigen::Matrix3d>& R) const {
  // Gated (tentative track, point) pairs with their cost (d^2 + ln det S, as
  // in Associate); a tentative track's hit is ambiguous when its gate holds
  // another point (e.g. UAVs in formation before the velocities are known,
  // where a track can hop from one to the next), or when another tentative
  // track explains its point almost as well (cost within ambiguity_margin).
  // So the huge gate of a far ghost's track (a clutter burst triangulated at
  // kilometres) does not make a precise track's point ambiguous: its ln det
  // S is far larger.
  struct Gated {
    int track, point;
    double cost;
  };
  std::vector<Gated> gated;
  for (int i : tentative) {
    const Track& t = tracks_[i];
    if (t.assigned_point < 0) continue;
    const Eigen::Vector3d p = t.current.x.head<3>();
    const double var = t.current.P.topLeftCorner<3, 3>().trace();
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      const Eigen::Vector3d& z = points[j].position_in_world;
      if (!z.allFinite() || (z - p).squaredNorm() > options_.gate_chi2 * (var + R[j].trace()))
        continue;
      const Innovation in = ComputeInnovation(t.current, z, R[j]);
      if (!in.valid || in.mahalanobis2 > options_.gate_chi2) continue;
      gated.push_back({i, j, in.mahalanobis2 + in.log_det_S});
    }
  }
  // The cost of each track's own hit.
  std::vector<double> own(tracks_.size(), std::numeric_limits<double>::infinity());
  for (const Gated& g : gated)
    if (tracks_[g.track].assigned_point == g.point) own[g.track] = g.cost;
  // A margin of 0 (ambiguity resolution off) treats any rival as ambiguous.
  const double margin = options_.ambiguity_margin > 0 ? options_.ambiguity_margin
                                                      : std::numeric_limits<double>::infinity();
  std::vector<char> ambiguous(tracks_.size(), 0);
  for (const Gated& g : gated) {
    if (tracks_[g.track].assigned_point != g.point) {
      // Another point in this track's gate that fits almost as well.
      if (g.cost < own[g.track] + margin) ambiguous[g.track] = 1;
      continue;
    }
    // Another tentative track for this track's point.
    for (const Gated& h : gated)
      if (h.point == g.point && h.track != g.track) ambiguous[g.track] = 1;
  }
  return ambiguous;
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
  best->bearing_ray.setZero();
  best->hit_history = tentative.hit_history;
  best->num_updates += tentative.num_updates;
  best->assigned_point = tentative.assigned_point;
  best->has_moved = true;
  best->reacquiring = false;
  ++stats_.tracks_continued;
  return true;
}

void Tracker::HoldSpeedLimit(Track* t) const {
  const double max_speed = options_.classes[t->class_index].max_speed_mps;
  const Eigen::Vector3d v = t->current.x.segment<3>(3);
  const double speed = v.norm();
  if (!(speed > max_speed)) return;
  t->current.x.segment<3>(3) = v * (max_speed / speed);
  t->posterior = t->current;
}

void Tracker::UpdateWithBearings(const std::vector<BearingObservation>& bearings,
                                 const std::vector<LocalizedPoint>& points) {
  if (!options_.bearing_updates || bearings.empty()) return;
  // Confirmed tracks without a point this frame (a held one has its point).
  std::vector<int> eligible;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    const Track& t = tracks_[i];
    if (t.status == TrackStatus::kConfirmed && t.assigned_point < 0 && !t.held)
      eligible.push_back(i);
  }
  if (eligible.empty()) return;
  const double floor_var = options_.min_bearing_sigma_rad * options_.min_bearing_sigma_rad;
  const double max_along2 =
      options_.bearing_max_along_ray_sigma_m * options_.bearing_max_along_ray_sigma_m;
  const double gate_radius = std::sqrt(options_.bearing_gate_chi2);
  std::vector<int> cameras;
  for (const BearingObservation& b : bearings) cameras.push_back(b.camera);
  std::sort(cameras.begin(), cameras.end());
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  // One camera after the other: a second camera's bearing is gated against
  // the state the first one updated (sequential EKF).
  for (int camera : cameras) {
    std::vector<int> cols;
    double max_noise_var = floor_var;  // largest candidate variance per axis
    for (int k = 0; k < static_cast<int>(bearings.size()); ++k) {
      const BearingObservation& b = bearings[k];
      if (b.camera != camera || !b.direction.allFinite() || !b.origin.allFinite() ||
          !b.covariance.allFinite())
        continue;
      cols.push_back(k);
      max_noise_var = std::max(max_noise_var, 0.5 * b.covariance.trace() + floor_var);
    }
    if (cols.empty()) continue;
    const Eigen::Vector3d origin = bearings[cols[0]].origin;  // the camera centre
    // Every confirmed track this camera may see among its unused candidates:
    // the eligible ones (rows of the assignment, first), then the ones that
    // take no bearing but may be hidden in one (merged into a blob with an
    // eligible track's UAV): held ones, ones whose point has no view in this
    // camera, and eligible ones past the range bound.
    std::vector<int> nodes = eligible;
    for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
      const Track& t = tracks_[i];
      if (t.status != TrackStatus::kConfirmed || t.assigned_point < 0) continue;
      const auto& views = points[t.assigned_point].views;
      if (std::none_of(views.begin(), views.end(),
                       [camera](const ViewRef& v) { return v.camera_index == camera; }))
        nodes.push_back(i);
    }
    for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
      if (tracks_[i].status == TrackStatus::kConfirmed && tracks_[i].held) nodes.push_back(i);
    const int rows = static_cast<int>(eligible.size());
    const int num_nodes = static_cast<int>(nodes.size());
    const int num_cols = static_cast<int>(cols.size());
    Eigen::MatrixXd cost =
        Eigen::MatrixXd::Constant(rows, num_cols, std::numeric_limits<double>::infinity());
    std::vector<BearingInnovation> innovations(static_cast<std::size_t>(rows) * num_cols);
    // Per track: predicted bearing and angular gate radius (largest sigma).
    std::vector<Eigen::Vector3d> predicted(num_nodes, Eigen::Vector3d::Zero());
    std::vector<double> radius(num_nodes, 0.0);
    for (int n = 0; n < num_nodes; ++n) {
      const Track& t = tracks_[nodes[n]];
      const Eigen::Vector3d d = t.current.x.head<3>() - origin;
      const double range = d.norm();
      if (!(range > 0.0)) continue;
      const Eigen::Vector3d ray = d / range;
      const Eigen::Matrix3d P = t.current.P.topLeftCorner<3, 3>();
      predicted[n] = ray;
      // trace(P) - ray^T P ray bounds the cross-ray variance from above.
      const double cross_var = std::max(0.0, P.trace() - ray.dot(P * ray)) / (range * range);
      radius[n] = gate_radius * std::sqrt(cross_var + max_noise_var);
      if (n >= rows) continue;
      // The bound: the range is only predicted; past this sigma along the
      // ray a bearing would hold a track whose position is unknown.
      if (ray.dot(P * ray) > max_along2) {
        ++stats_.bearing_range_refusals;
        continue;
      }
      for (int c = 0; c < num_cols; ++c) {
        const BearingObservation& b = bearings[cols[c]];
        // Cheap bound first (chord ~ angle for small angles).
        if ((b.direction - ray).norm() > 1.5 * radius[n]) continue;
        const BearingInnovation in =
            ComputeBearingInnovation(t.current, b.origin, b.direction,
                                     b.covariance + floor_var * Eigen::Matrix3d::Identity());
        if (!in.valid || in.mahalanobis2 > options_.bearing_gate_chi2) continue;
        cost(n, c) = in.mahalanobis2 + in.log_det_S;
        innovations[static_cast<std::size_t>(n) * num_cols + c] = in;
      }
    }
    if (!cost.array().isFinite().any()) continue;
    // Clusters of tracks whose gates overlap in this camera and of the
    // candidates gated by the eligible ones. A cluster with fewer candidates
    // than tracks may be UAVs this camera sees as one blob: a bearing would
    // pull a track onto the other, so none of them takes one
    // (docs/tracking.md).
    DisjointSets sets(num_nodes + num_cols);
    for (int n = 0; n < num_nodes; ++n) {
      if (radius[n] <= 0.0) continue;
      if (n < rows)
        for (int c = 0; c < num_cols; ++c)
          if (std::isfinite(cost(n, c))) sets.Union(n, num_nodes + c);
      for (int m = n + 1; m < num_nodes; ++m)
        if (radius[m] > 0.0 && (predicted[n] - predicted[m]).norm() <= radius[n] + radius[m])
          sets.Union(n, m);
    }
    std::vector<int> cluster_tracks(num_nodes + num_cols, 0);
    std::vector<int> cluster_candidates(num_nodes + num_cols, 0);
    for (int n = 0; n < num_nodes; ++n)
      if (radius[n] > 0.0) ++cluster_tracks[sets.Find(n)];
    for (int c = 0; c < num_cols; ++c)
      if (cost.col(c).array().isFinite().any()) ++cluster_candidates[sets.Find(num_nodes + c)];
    for (int r = 0; r < rows; ++r) {
      const int root = sets.Find(r);
      if (cluster_tracks[root] >= 2 && cluster_candidates[root] < cluster_tracks[root] &&
          cost.row(r).array().isFinite().any()) {
        cost.row(r).setConstant(std::numeric_limits<double>::infinity());
        ++stats_.bearing_ambiguous;
      }
    }
    const AssignmentResult result = SolveAssignment(cost);
    // Another track without a candidate of its own here, predicted within
    // bearing_merge_radius_rad of `direction`: its UAV may be in that blob.
    auto near_unseen_track = [&](int row, const Eigen::Vector3d& direction) {
      for (int n = 0; n < num_nodes; ++n) {
        if (n == row || radius[n] <= 0.0 || (n < rows && result.row_to_col[n] >= 0)) continue;
        if ((predicted[n] - direction).norm() < options_.bearing_merge_radius_rad) return true;
      }
      return false;
    };
    for (int r = 0; r < rows; ++r) {
      const int c = result.row_to_col[r];
      if (c < 0) continue;
      if (near_unseen_track(r, bearings[cols[c]].direction)) {
        ++stats_.bearing_ambiguous;
        continue;
      }
      // Two candidates near one track (or two tracks near one candidate)
      // that fit about as well: a bearing could swap them, take none. (No
      // alternative without a second finite entry in the row or column.)
      const bool rivals = (cost.row(r).array().isFinite().count() > 1) ||
                          (cost.col(c).array().isFinite().count() > 1);
      if (rivals && Ambiguous(cost, result, r)) {
        ++stats_.bearing_ambiguous;
        continue;
      }
      Track& t = tracks_[eligible[r]];
      t.bearing_ray = predicted[r];
      t.current = UpdateState(t.current, innovations[static_cast<std::size_t>(r) * num_cols + c]);
      HoldSpeedLimit(&t);
      t.posterior = t.current;
      t.update_time = time_;
      t.support_time = time_;
      t.bearing_update = true;
      ++stats_.bearing_updates;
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

TrackState Tracker::Report(const Track& t) const {
  TrackState s;
  s.id = t.id;
  s.status = t.status;
  if (t.status == TrackStatus::kConfirmed && t.assigned_point < 0)
    s.status = TrackStatus::kCoasting;
  s.class_index = t.class_index;
  s.frame = frame_;
  s.time = time_;
  s.last_update_time = t.point_time;
  s.bearing_update = t.bearing_update;
  s.position = t.current.Position();
  s.velocity = t.current.Velocity();
  s.acceleration = t.current.Acceleration();
  s.position_covariance = t.current.PositionCovariance();
  s.velocity_covariance = t.current.VelocityCovariance();
  s.num_updates = t.num_updates;
  s.score = t.score;
  s.assigned_point = t.assigned_point;
  return s;
}

std::vector<PredictedTarget> ToPredictedTargets(const std::vector<TrackPrediction>& predictions) {
  std::vector<PredictedTarget> targets;
  targets.reserve(predictions.size());
  for (const TrackPrediction& p : predictions)
    targets.push_back({p.position, p.position_covariance});
  return targets;
}

std::vector<TrackPrediction> Tracker::Predict(TimeNs time) const {
  std::vector<TrackPrediction> out;
  for (const Track& t : tracks_) {
    if (t.status != TrackStatus::kConfirmed) continue;
    const double dt = std::max(0.0, NsToSeconds(time - t.update_time));
    const KinematicState s =
        PredictState(options_.motion_model, t.posterior, dt, NoisePsd(t.class_index));
    TrackPrediction p;
    p.id = t.id;
    p.status = t.update_time == time_ && t.assigned_point >= 0 ? TrackStatus::kConfirmed
                                                               : TrackStatus::kCoasting;
    p.position = s.Position();
    p.velocity = s.Velocity();
    p.position_covariance = s.PositionCovariance();
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const TrackPrediction& a, const TrackPrediction& b) { return a.id < b.id; });
  return out;
}

std::vector<TrackState> Tracker::AllTracks() const {
  std::vector<TrackState> out;
  for (const Track& t : tracks_) out.push_back(Report(t));
  return out;
}

bool Tracker::SetTrackClass(TrackId id, int class_index) {
  if (class_index < 0 || class_index >= static_cast<int>(options_.classes.size()))
    throw std::invalid_argument("Tracker::SetTrackClass: class index " +
                                std::to_string(class_index) + " out of range");
  for (Track& t : tracks_)
    if (t.id == id && id >= 0) {
      t.class_index = class_index;
      return true;
    }
  return false;
}

}  // namespace skywatch
