// Association of a frame's points to the tracks: chi-square gating with the
// kinematic bounds, clusters of linked pairs, a global (Hungarian)
// assignment per cluster, ambiguity holds for the established tracks
// (docs/tracking.md, "Association").
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/geometry/assignment.h"
#include "engine/tracking/disjoint_sets.h"
#include "engine/tracking/tracker.h"

namespace skywatch {
namespace {

constexpr size_t kMaxAmbiguityClusterTracks = 8;

}  // namespace

struct Tracker::GatedPair {
  int track;  // index into track_indices
  int point;
  double cost;
};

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

std::vector<Tracker::GatedPair> Tracker::GatePairs(
    const std::vector<int>& track_indices, const std::vector<LocalizedPoint>& points,
    const std::vector<Eigen::Matrix3d>& point_covariances, const std::vector<char>& point_used) {
  std::vector<GatedPair> pairs;
  const int num_tracks = static_cast<int>(track_indices.size());
  const int num_points = static_cast<int>(points.size());
  for (int a = 0; a < num_tracks; ++a) {
    Track& track = tracks_[track_indices[a]];
    const Eigen::Vector3d p = track.current.x.head<3>();
    const double track_var = track.current.P.topLeftCorner<3, 3>().trace();
    for (int j = 0; j < num_points; ++j) {
      if (point_used[j]) continue;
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
  return pairs;
}

void Tracker::Associate(const std::vector<int>& track_indices,
                        const std::vector<LocalizedPoint>& points,
                        const std::vector<Eigen::Matrix3d>& point_covariances,
                        bool resolve_ambiguity, std::vector<char>* point_used) {
  const std::vector<GatedPair> pairs =
      GatePairs(track_indices, points, point_covariances, *point_used);
  if (pairs.empty()) return;
  const int num_tracks = static_cast<int>(track_indices.size());
  const int num_points = static_cast<int>(points.size());
  std::vector<int> tracks_gating(num_points, 0);
  for (const GatedPair& pr : pairs) ++tracks_gating[pr.point];

  // Clusters of tracks and points linked by gated pairs.
  DisjointSets sets(num_tracks + num_points);
  for (const GatedPair& pr : pairs) sets.Union(pr.track, num_tracks + pr.point);
  std::vector<std::vector<int>> cluster_pairs(num_tracks + num_points);
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i)
    cluster_pairs[sets.Find(pairs[i].track)].push_back(i);

  for (const auto& members : cluster_pairs) {
    if (members.empty()) continue;
    if (members.size() == 1) {
      const GatedPair& pr = pairs[members[0]];
      tracks_[track_indices[pr.track]].assigned_point = pr.point;
      (*point_used)[pr.point] = 1;
      continue;
    }
    AssignCluster(pairs, members, track_indices, tracks_gating, resolve_ambiguity, point_used);
  }
}

void Tracker::AssignCluster(const std::vector<GatedPair>& pairs, const std::vector<int>& members,
                            const std::vector<int>& track_indices,
                            const std::vector<int>& tracks_gating, bool resolve_ambiguity,
                            std::vector<char>* point_used) {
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
    const int r =
        static_cast<int>(std::lower_bound(rows.begin(), rows.end(), pairs[i].track) - rows.begin());
    const int c =
        static_cast<int>(std::lower_bound(cols.begin(), cols.end(), pairs[i].point) - cols.begin());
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
    Track& track = tracks_[track_indices[rows[r]]];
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
      std::vector<int> holding;
      for (int r2 = 0; r2 < static_cast<int>(rows.size()); ++r2) {
        Track& other = tracks_[track_indices[rows[r2]]];
        if (std::isfinite(cost(r2, c)) &&
            NsToSeconds(time_ - other.update_time) < options_.ambiguity_max_hold_s) {
          other.held = true;
          holding.push_back(track_indices[rows[r2]]);
        }
      }
      if (merged) MarkMerged(holding);
      ++stats_.ambiguous_holds;
      continue;
    }
    track.assigned_point = cols[c];
    (*point_used)[cols[c]] = 1;
  }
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

}  // namespace skywatch
