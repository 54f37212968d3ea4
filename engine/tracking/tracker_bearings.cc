// Single-view (bearing-only) updates of the confirmed tracks that got no
// point this frame, one camera after the other (docs/tracking.md,
// "Single-view (bearing-only) updates"): per camera, the usable bearings,
// the tracks it may see, the gate, the merged-blob refusals, then a
// one-to-one assignment and the EKF updates.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "engine/geometry/assignment.h"
#include "engine/tracking/disjoint_sets.h"
#include "engine/tracking/tracker.h"

namespace skywatch {

// One camera's assignment problem.
struct Tracker::CameraBearings {
  int camera = -1;
  std::vector<int> cols;       // indices into the bearings: this camera's usable ones
  double max_noise_var = 0.0;  // largest candidate variance per axis (floored)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // the camera centre
  // Every confirmed track this camera may see among its unused candidates:
  // the eligible ones (rows of the assignment, first), then the ones that
  // take no bearing but may be hidden in one (merged into a blob with an
  // eligible track's UAV): held ones, ones whose point has no view in this
  // camera, and eligible ones past the range bound.
  std::vector<int> nodes;
  int rows = 0;
  Eigen::MatrixXd cost;  // rows x cols: d^2 + ln det S, infinite outside the gate
  std::vector<BearingInnovation> innovations;  // row-major, rows x cols
  // Per node: predicted bearing and angular gate radius (largest sigma; 0
  // for a track at the camera centre).
  std::vector<Eigen::Vector3d> predicted;
  std::vector<double> radius;
};

void Tracker::UpdateWithBearings(const std::vector<BearingObservation>& bearings,
                                 const std::vector<LocalizedPoint>& points) {
  if (!options_.bearing_updates || bearings.empty()) return;
  const std::vector<int> eligible = BearingEligibleTracks();
  if (eligible.empty()) return;
  std::vector<int> cameras;
  for (const BearingObservation& b : bearings) cameras.push_back(b.camera);
  std::sort(cameras.begin(), cameras.end());
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  // One camera after the other: a second camera's bearing is gated against
  // the state the first one updated (sequential EKF).
  std::vector<CameraBearings> seen;
  for (int camera : cameras) {
    CameraBearings cb;
    if (!CollectCameraBearings(camera, bearings, &cb)) continue;
    ListBearingTracks(eligible, points, &cb);
    if (GateBearings(bearings, &cb)) {
      RefuseBearingsOfMergedClusters(&cb);
      ApplyBearings(bearings, eligible, cb);
    }
    seen.push_back(std::move(cb));
  }
  // The merged blobs once every camera's own bearings are in: a group that
  // some camera sees apart takes no blob (ShareMergedBlobs). Each camera's
  // groups and gates are those of its pass above; the shared update itself
  // starts from the tracks' current states.
  if (!options_.share_merged_blobs) return;
  std::vector<char> own_bearing(tracks_.size(), 0);
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    own_bearing[i] = !tracks_[i].bearing_views.empty();
  for (const CameraBearings& cb : seen) ShareMergedBlobs(bearings, cb, own_bearing);
}

std::vector<int> Tracker::BearingEligibleTracks() const {
  // Confirmed tracks without a point this frame (a held one has its point).
  std::vector<int> eligible;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    const Track& t = tracks_[i];
    if (t.status == TrackStatus::kConfirmed && t.assigned_point < 0 && !t.held)
      eligible.push_back(i);
  }
  return eligible;
}

bool Tracker::CollectCameraBearings(int camera, const std::vector<BearingObservation>& bearings,
                                    CameraBearings* cb) const {
  const double floor_var = options_.min_bearing_sigma_rad * options_.min_bearing_sigma_rad;
  cb->camera = camera;
  cb->max_noise_var = floor_var;
  for (int k = 0; k < static_cast<int>(bearings.size()); ++k) {
    const BearingObservation& b = bearings[k];
    if (b.camera != camera || !b.direction.allFinite() || !b.origin.allFinite() ||
        !b.covariance.allFinite())
      continue;
    cb->cols.push_back(k);
    cb->max_noise_var = std::max(cb->max_noise_var, 0.5 * b.covariance.trace() + floor_var);
  }
  if (cb->cols.empty()) return false;
  cb->origin = bearings[cb->cols[0]].origin;
  return true;
}

void Tracker::ListBearingTracks(const std::vector<int>& eligible,
                                const std::vector<LocalizedPoint>& points,
                                CameraBearings* cb) const {
  const int camera = cb->camera;
  cb->nodes = eligible;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    const Track& t = tracks_[i];
    if (t.status != TrackStatus::kConfirmed || t.assigned_point < 0) continue;
    const auto& views = points[t.assigned_point].views;
    if (std::none_of(views.begin(), views.end(),
                     [camera](const ViewRef& v) { return v.camera_index == camera; }))
      cb->nodes.push_back(i);
  }
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    if (tracks_[i].status == TrackStatus::kConfirmed && tracks_[i].held) cb->nodes.push_back(i);
  cb->rows = static_cast<int>(eligible.size());
}

bool Tracker::GateBearings(const std::vector<BearingObservation>& bearings, CameraBearings* cb) {
  const double floor_var = options_.min_bearing_sigma_rad * options_.min_bearing_sigma_rad;
  const double max_along2 =
      options_.bearing_max_along_ray_sigma_m * options_.bearing_max_along_ray_sigma_m;
  const double gate_radius = std::sqrt(options_.bearing_gate_chi2);
  const int rows = cb->rows;
  const int num_nodes = static_cast<int>(cb->nodes.size());
  const int num_cols = static_cast<int>(cb->cols.size());
  cb->cost = Eigen::MatrixXd::Constant(rows, num_cols, std::numeric_limits<double>::infinity());
  cb->innovations.assign(static_cast<std::size_t>(rows) * num_cols, BearingInnovation());
  cb->predicted.assign(num_nodes, Eigen::Vector3d::Zero());
  cb->radius.assign(num_nodes, 0.0);
  for (int n = 0; n < num_nodes; ++n) {
    const Track& t = tracks_[cb->nodes[n]];
    const Eigen::Vector3d d = t.current.x.head<3>() - cb->origin;
    const double range = d.norm();
    if (!(range > 0.0)) continue;
    const Eigen::Vector3d ray = d / range;
    const Eigen::Matrix3d P = t.current.P.topLeftCorner<3, 3>();
    cb->predicted[n] = ray;
    // trace(P) - ray^T P ray bounds the cross-ray variance from above.
    const double cross_var = std::max(0.0, P.trace() - ray.dot(P * ray)) / (range * range);
    cb->radius[n] = gate_radius * std::sqrt(cross_var + cb->max_noise_var);
    if (n >= rows) continue;
    // The bound: the range is only predicted; past this sigma along the
    // ray a bearing would hold a track whose position is unknown.
    if (ray.dot(P * ray) > max_along2) {
      ++stats_.bearing_range_refusals;
      continue;
    }
    for (int c = 0; c < num_cols; ++c) {
      const BearingObservation& b = bearings[cb->cols[c]];
      // Cheap bound first (chord ~ angle for small angles).
      if ((b.direction - ray).norm() > 1.5 * cb->radius[n]) continue;
      const BearingInnovation in = ComputeBearingInnovation(
          t.current, b.origin, b.direction, b.covariance + floor_var * Eigen::Matrix3d::Identity());
      if (!in.valid || in.mahalanobis2 > options_.bearing_gate_chi2) continue;
      cb->cost(n, c) = in.mahalanobis2 + in.log_det_S;
      cb->innovations[static_cast<std::size_t>(n) * num_cols + c] = in;
    }
  }
  return cb->cost.array().isFinite().any();
}

void Tracker::RefuseBearingsOfMergedClusters(CameraBearings* cb) {
  // Clusters of tracks whose gates overlap in this camera and of the
  // candidates gated by the eligible ones. A cluster with fewer candidates
  // than tracks may be UAVs this camera sees as one blob: a bearing would
  // pull a track onto the other, so none of them takes one
  // (docs/tracking.md).
  const int rows = cb->rows;
  const int num_nodes = static_cast<int>(cb->nodes.size());
  const int num_cols = static_cast<int>(cb->cols.size());
  Eigen::MatrixXd& cost = cb->cost;
  DisjointSets sets(num_nodes + num_cols);
  for (int n = 0; n < num_nodes; ++n) {
    if (cb->radius[n] <= 0.0) continue;
    if (n < rows)
      for (int c = 0; c < num_cols; ++c)
        if (std::isfinite(cost(n, c))) sets.Union(n, num_nodes + c);
    for (int m = n + 1; m < num_nodes; ++m)
      if (cb->radius[m] > 0.0 &&
          (cb->predicted[n] - cb->predicted[m]).norm() <= cb->radius[n] + cb->radius[m])
        sets.Union(n, m);
  }
  std::vector<int> cluster_tracks(num_nodes + num_cols, 0);
  std::vector<int> cluster_candidates(num_nodes + num_cols, 0);
  for (int n = 0; n < num_nodes; ++n)
    if (cb->radius[n] > 0.0) ++cluster_tracks[sets.Find(n)];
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
}

void Tracker::ApplyBearings(const std::vector<BearingObservation>& bearings,
                            const std::vector<int>& eligible, const CameraBearings& cb) {
  const int rows = cb.rows;
  const int num_nodes = static_cast<int>(cb.nodes.size());
  const int num_cols = static_cast<int>(cb.cols.size());
  const Eigen::MatrixXd& cost = cb.cost;
  const AssignmentResult result = SolveAssignment(cost);
  // Another track without a candidate of its own here, predicted within
  // bearing_merge_radius_rad plus the blob's half size of its bearing: its
  // UAV may be in that blob.
  auto near_unseen_track = [&](int row, const BearingObservation& blob) {
    const double radius = options_.bearing_merge_radius_rad + blob.half_size_rad;
    for (int n = 0; n < num_nodes; ++n) {
      if (n == row || cb.radius[n] <= 0.0 || (n < rows && result.row_to_col[n] >= 0)) continue;
      if ((cb.predicted[n] - blob.direction).norm() < radius) return true;
    }
    return false;
  };
  for (int r = 0; r < rows; ++r) {
    const int c = result.row_to_col[r];
    if (c < 0) continue;
    if (near_unseen_track(r, bearings[cb.cols[c]])) {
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
    t.bearing_ray = cb.predicted[r];
    t.current = UpdateState(t.current, cb.innovations[static_cast<std::size_t>(r) * num_cols + c]);
    HoldSpeedLimit(&t);
    t.posterior = t.current;
    t.update_time = time_;
    t.support_time = time_;
    t.bearing_update = true;
    t.bearing_views.push_back({bearings[cb.cols[c]].camera, bearings[cb.cols[c]].candidate});
    ++stats_.bearing_updates;
  }
}

void Tracker::ShareMergedBlobs(const std::vector<BearingObservation>& bearings,
                               const CameraBearings& cb, const std::vector<char>& own_bearing) {
  const int camera = cb.camera;
  const int num_nodes = static_cast<int>(cb.nodes.size());
  const int num_cols = static_cast<int>(cb.cols.size());
  // This camera's candidates that a bearing update took.
  std::vector<char> taken(num_cols, 0);
  for (const Track& t : tracks_)
    for (const ViewRef& v : t.bearing_views)
      for (int c = 0; c < num_cols; ++c)
        if (v.camera_index == camera && bearings[cb.cols[c]].candidate == v.candidate_index)
          taken[c] = 1;
  // Groups of tracks predicted within the merge radius of each other here.
  DisjointSets sets(num_nodes);
  for (int n = 0; n < num_nodes; ++n)
    for (int m = n + 1; m < num_nodes; ++m)
      if (cb.radius[n] > 0.0 && cb.radius[m] > 0.0 &&
          (cb.predicted[n] - cb.predicted[m]).norm() < options_.bearing_merge_radius_rad)
        sets.Union(n, m);
  std::vector<std::vector<int>> groups(num_nodes);
  for (int n = 0; n < num_nodes; ++n)
    if (cb.radius[n] > 0.0) groups[sets.Find(n)].push_back(n);
  for (const std::vector<int>& group : groups) {
    if (group.size() < 2) continue;
    // A track with a candidate of its own in any camera this frame: a camera
    // sees them apart. The blob's centre is a contrast-weighted mean of the
    // UAVs in it, so beside another camera's own bearing it would
    // triangulate each track at a wrong range (near-collision seed 24 moved
    // uav2's track 1.4 m along the rays so, docs/tracking.md).
    if (std::any_of(group.begin(), group.end(),
                    [&](int n) { return n < cb.rows && own_bearing[cb.nodes[n]]; }))
      continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int n : group) centre += cb.predicted[n];
    centre.normalize();
    // Exactly one unused candidate near them, whose blob covers each one.
    int blob = -1, near = 0;
    for (int c = 0; c < num_cols; ++c)
      if (!taken[c] &&
          (bearings[cb.cols[c]].direction - centre).norm() < options_.bearing_merge_radius_rad) {
        blob = c;
        ++near;
      }
    if (near != 1) continue;
    const BearingObservation& b = bearings[cb.cols[blob]];
    if (std::any_of(group.begin(), group.end(), [&](int n) {
          return (cb.predicted[n] - b.direction).norm() > b.half_size_rad + cb.radius[n];
        }))
      continue;
    // Where each UAV is inside the blob (its centre is a contrast-weighted
    // mean) is not measured: the group's spread is added to the noise.
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (int n : group)
      spread += (cb.predicted[n] - centre) * (cb.predicted[n] - centre).transpose();
    spread /= static_cast<double>(group.size());
    std::vector<int> takers;
    for (int n : group)
      if (n < cb.rows) takers.push_back(cb.nodes[n]);
    if (!ApplySharedBearing(takers, b, centre, spread)) continue;
    std::vector<int> members;
    for (int n : group) members.push_back(cb.nodes[n]);
    MarkMerged(members);
  }
}

bool Tracker::ApplySharedBearing(const std::vector<int>& takers, const BearingObservation& blob,
                                 const Eigen::Vector3d& centre, const Eigen::Matrix3d& spread) {
  const double floor_var = options_.min_bearing_sigma_rad * options_.min_bearing_sigma_rad;
  const double max_along2 =
      options_.bearing_max_along_ray_sigma_m * options_.bearing_max_along_ray_sigma_m;
  // The tracks whose range is still known, and their mean state.
  std::vector<int> members;
  KinematicState group;
  group.x.setZero();
  group.P.setZero();
  for (int i : takers) {
    const KinematicState& s = tracks_[i].current;
    const Eigen::Vector3d ray = (s.x.head<3>() - blob.origin).normalized();
    if (ray.dot(s.P.topLeftCorner<3, 3>() * ray) > max_along2) {
      ++stats_.bearing_range_refusals;
      continue;
    }
    members.push_back(i);
    group.x += s.x;
    group.P += s.P;
  }
  if (members.empty()) return false;
  group.x /= static_cast<double>(members.size());
  group.P /= static_cast<double>(members.size());
  const Eigen::Vector3d d = group.x.head<3>() - blob.origin;
  const double range = d.norm();
  const Eigen::Vector3d ray = d / range;
  const Eigen::Matrix3d P = group.P.topLeftCorner<3, 3>();
  // Only once the group's own prediction is no better than the blob: while
  // its cross-ray variance is below the group's spread, a blob whose centre
  // is a contrast-weighted mean would pull the group more than it informs
  // it (a crossing's short merge is coasted, as before).
  if ((P.trace() - ray.dot(P * ray)) / (range * range) < spread.trace()) return false;
  // The blob as the bearing of these tracks' mean: shifted by its predicted
  // offset from the whole group's mean bearing. One gain for all of them
  // (UpdateGroup): the group moves, their relative positions and
  // velocities stay what their own filters predict.
  const BearingInnovation in =
      ComputeBearingInnovation(group, blob.origin, (blob.direction + ray - centre).normalized(),
                               blob.covariance + spread + floor_var * Eigen::Matrix3d::Identity());
  if (!in.valid || in.mahalanobis2 > options_.bearing_gate_chi2) return false;
  std::vector<KinematicState*> states;
  for (int i : members) states.push_back(&tracks_[i].current);
  UpdateGroup(group, in, states);
  for (int i : members) {
    Track& t = tracks_[i];
    t.bearing_ray = (t.current.x.head<3>() - blob.origin).normalized();
    HoldSpeedLimit(&t);
    t.posterior = t.current;
    t.update_time = time_;
    t.support_time = time_;
    t.bearing_update = true;
    t.bearing_views.push_back({blob.camera, blob.candidate});
    ++stats_.bearing_updates;
    ++stats_.merged_bearing_updates;
  }
  return true;
}

void Tracker::MarkMerged(const std::vector<int>& group) {
  for (int i : group)
    for (int j : group) {
      if (i == j || tracks_[j].id < 0) continue;
      std::vector<TrackId>& with = tracks_[i].merged_with;
      if (std::find(with.begin(), with.end(), tracks_[j].id) == with.end())
        with.push_back(tracks_[j].id);
    }
}

}  // namespace skywatch
