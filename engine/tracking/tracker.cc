#include "engine/tracking/tracker.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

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
  row.target_class = s.target_class;
  row.class_score = s.class_score;
  return row;
}

Tracker::Tracker(TrackerOptions options) : options_(std::move(options)) { options_.Check(); }

double Tracker::NoisePsd(int class_index) const {
  const auto& c = options_.classes[class_index];
  return options_.motion_model == MotionModel::kConstantAcceleration ? c.jerk_noise_psd
                                                                     : c.accel_noise_psd;
}

std::vector<TrackState> Tracker::Update(FrameIndex frame, TimeNs time,
                                        const std::vector<LocalizedPoint>& points,
                                        const std::vector<BearingObservation>& bearings) {
  BeginFrame(frame, time, points);
  std::vector<char> used(points.size(), 0);
  const std::vector<Eigen::Matrix3d> R = PointCovariances(points, &used);
  PredictTracks();

  // Cascade: established tracks (confirmed and static) first, then the
  // tentative ones on the points left; clutter-born candidates never take a
  // point from an established track.
  std::vector<int> established, tentative;
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    (tracks_[i].status == TrackStatus::kTentative ? tentative : established).push_back(i);
  Associate(established, points, R, /*resolve_ambiguity=*/true, &used);
  Associate(tentative, points, R, /*resolve_ambiguity=*/false, &used);
  const std::vector<char> ambiguous = AmbiguousTentativeHits(tentative, points, R);

  std::vector<char> drop(tracks_.size(), 0);
  UpdateWithPoints(points, R, ambiguous, &drop);
  UpdateWithBearings(bearings, points);
  StartTentativeTracks(points, R, used, established, &drop);
  AdvanceLifeCycle(&drop);
  RemoveDropped(drop);
  return ReportedTracks();
}

void Tracker::Restart() {
  tracks_.clear();
  started_ = false;
  ++stats_.restarts;
}

void Tracker::BeginFrame(FrameIndex frame, TimeNs time, const std::vector<LocalizedPoint>& points) {
  if (started_ && time < time_)
    throw std::invalid_argument("Tracker::Update: time " + std::to_string(time) +
                                " ns is before the previous frame's " + std::to_string(time_));
  started_ = true;
  frame_ = frame;
  time_ = time;
  ++stats_.frames;
  stats_.points += static_cast<std::int64_t>(points.size());
}

std::vector<Eigen::Matrix3d> Tracker::PointCovariances(const std::vector<LocalizedPoint>& points,
                                                       std::vector<char>* used) {
  const int num_points = static_cast<int>(points.size());
  std::vector<Eigen::Matrix3d> R(num_points);
  const double floor_var = options_.min_point_sigma_m * options_.min_point_sigma_m;
  for (int j = 0; j < num_points; ++j) {
    const auto& pt = points[j];
    R[j] =
        0.5 * (pt.covariance + pt.covariance.transpose()) + floor_var * Eigen::Matrix3d::Identity();
    const bool ok = Finite(pt.position_in_world) && R[j].allFinite() &&
                    Eigen::LLT<Eigen::Matrix3d>(R[j]).info() == Eigen::Success;
    if (!ok) {
      (*used)[j] = 1;  // never assigned, never seeds a track
      ++stats_.rejected_points;
    }
  }
  return R;
}

void Tracker::PredictTracks() {
  for (Track& t : tracks_) {
    const double dt = NsToSeconds(time_ - t.update_time);
    const double psd = NoisePsd(t.class_index);
    t.current = PredictState(options_.motion_model, t.posterior, dt, psd);
    // F P F^T alone: the predicted covariance minus what the noise added.
    t.deterministic_position_var =
        std::max(0.0, t.current.P.topLeftCorner<3, 3>().trace() -
                          3.0 * ProcessNoisePositionVariance(options_.motion_model, dt, psd));
    t.assigned_point = -1;
    t.held = false;
    t.bearing_update = false;
    t.bearing_views.clear();
    t.merged_with.clear();
    t.hit_history <<= 1;
  }
}

void Tracker::UpdateWithPoints(const std::vector<LocalizedPoint>& points,
                               const std::vector<Eigen::Matrix3d>& R,
                               const std::vector<char>& ambiguous, std::vector<char>* drop) {
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i) {
    Track& t = tracks_[i];
    if (t.assigned_point < 0) {
      MissPoint(&t);
      continue;
    }
    // A point a tentative track shares with another, or chose among several,
    // updates it but is no evidence that it is a target.
    if (!UpdateWithPoint(&t, points[t.assigned_point], R[t.assigned_point], ambiguous[i]))
      (*drop)[i] = 1;
  }
}

void Tracker::MissPoint(Track* t) const {
  if (t->held) {
    t->support_time = time_;
    t->bearing_ray.setZero();
  }
  t->score += std::log1p(-options_.detection_probability);
}

bool Tracker::UpdateWithPoint(Track* track, const LocalizedPoint& point, const Eigen::Matrix3d& R,
                              bool ambiguous_hit) {
  Track& t = *track;
  const auto& z = point.position_in_world;
  const Innovation in = ComputeInnovation(t.current, z, R);
  if (!ambiguous_hit) t.score += HitScore(in, point);
  if (t.status != TrackStatus::kTentative &&
      NsToSeconds(time_ - t.point_time) > options_.report_coast_s) {
    t.before_reacquisition = t.posterior;
    t.before_reacquisition_time = t.update_time;
    t.reacquiring = true;
  } else if ((t.hit_history & 7) == 6) {
    t.reacquiring = false;  // this is the third update in a row
  }
  t.current = UpdateState(t.current, in);
  t.posterior = t.current;
  t.update_time = time_;
  t.support_time = time_;
  t.point_time = time_;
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
        ++stats_.false_targets;  // faster than this class can fly
        return false;
      }
    } else {
      HoldSpeedLimit(&t);
    }
  }
  if (!t.has_moved) t.has_moved = Moved(&t, z, R);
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

void Tracker::RemoveDropped(const std::vector<char>& drop) {
  std::vector<Track> kept;
  kept.reserve(tracks_.size());
  for (int i = 0; i < static_cast<int>(tracks_.size()); ++i)
    if (!drop[i]) kept.push_back(std::move(tracks_[i]));
  tracks_.swap(kept);
}

std::vector<TrackState> Tracker::ReportedTracks() const {
  std::vector<TrackState> reported;
  for (const Track& t : tracks_) {
    if (t.status != TrackStatus::kConfirmed) continue;
    if (NsToSeconds(time_ - t.support_time) > options_.report_coast_s) continue;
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
  s.bearing_views = t.bearing_views;
  if (!t.merged_with.empty()) {
    // Honest while merged: the group's spread joins the covariance.
    s.merged_with = t.merged_with;
    std::sort(s.merged_with.begin(), s.merged_with.end());
    std::vector<Eigen::Vector3d> positions = {s.position};
    for (const Track& o : tracks_)
      if (std::find(s.merged_with.begin(), s.merged_with.end(), o.id) != s.merged_with.end())
        positions.push_back(o.current.Position());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : positions) mean += p;
    mean /= static_cast<double>(positions.size());
    for (const auto& p : positions)
      s.position_covariance += (p - mean) * (p - mean).transpose() / positions.size();
  }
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
