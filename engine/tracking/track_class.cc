#include "engine/tracking/track_class.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

constexpr int kOther = static_cast<int>(TargetClass::kUnknown);
constexpr double kLogSqrt2Pi = 0.91893853320467274178;

double LogNormal(double x, double mean, double var) {
  const double d = x - mean;
  return -0.5 * d * d / var - 0.5 * std::log(var) - kLogSqrt2Pi;
}

double LogSumExp(double a, double b) {
  const double m = std::max(a, b);
  return m + std::log(std::exp(a - m) + std::exp(b - m));
}

// ln p(x | H) of one feature, the measurement's noise variance added to
// each hypothesis's; a named class's density mixed with other's.
ClassVector FeatureLogLikelihood(const FeatureModel& m, double x, double noise_var,
                                 double outlier) {
  ClassVector out{};
  const double other = LogNormal(x, m.mean[kOther], m.sigma[kOther] * m.sigma[kOther] + noise_var);
  for (int h = 0; h < kNumTargetClasses; ++h) {
    if (h == kOther) {
      out[h] = other;
      continue;
    }
    const double own = LogNormal(x, m.mean[h], m.sigma[h] * m.sigma[h] + noise_var);
    out[h] = LogSumExp(std::log1p(-outlier) + own, std::log(outlier) + other);
  }
  return out;
}

void Add(ClassVector* sum, const ClassVector& term) {
  for (int h = 0; h < kNumTargetClasses; ++h) (*sum)[h] += term[h];
}

// A candidate's class probabilities: the classifier's, or, read from a
// file that has only class and class_score, the score on its class and the
// rest spread evenly (unknown: no information).
ClassVector CandidateProbabilities(const Observation2d& row) {
  const auto& p = row.class_probabilities;
  if (std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v) && v >= 0; }))
    return p;
  ClassVector out;
  if (row.target_class == TargetClass::kUnknown) {
    out.fill(1.0 / kNumTargetClasses);
    return out;
  }
  const double s = std::clamp(row.class_score, 0.0, 1.0);
  out.fill((1.0 - s) / (kNumTargetClasses - 1));
  out[static_cast<int>(row.target_class)] = s;
  return out;
}

// Whether a candidate's class says anything: the classifier gives a
// tracklet with no feature frames yet exactly uniform probabilities (its
// placeholder). Rows read from a file (no probabilities) always count.
bool HasEvidence(const Observation2d& row) {
  const auto& p = row.class_probabilities;
  if (!std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); })) return true;
  return !std::all_of(p.begin(), p.end(), [](double v) { return v == 1.0 / kNumTargetClasses; });
}

// One camera's log-likelihood ratios: ln((1 - e) p + e / 4), centred on
// the most likely hypothesis (0) and floored at -cap.
ClassVector CameraLogRatio(const ClassVector& p, double e, double cap) {
  ClassVector l{};
  for (int h = 0; h < kNumTargetClasses; ++h)
    l[h] = std::log((1 - e) * p[h] + e / kNumTargetClasses);
  const double top = *std::max_element(l.begin(), l.end());
  for (double& v : l) v = std::max(v - top, -cap);
  return l;
}

// Angle between the bearings of two pixels of one camera; false where the
// model has none.
bool PixelAngle(const Camera& camera, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                double* angle) {
  const auto ba = camera.CamFromImg(a);
  const auto bb = camera.CamFromImg(b);
  if (!ba || !bb) return false;
  *angle = std::atan2(ba->cross(*bb).norm(), ba->dot(*bb));
  return true;
}

}  // namespace

void FeatureModel::Check(const char* name) const {
  for (int h = 0; h < kNumTargetClasses; ++h) {
    if (!std::isfinite(mean[h]) || !std::isfinite(sigma[h]) || sigma[h] <= 0)
      throw std::invalid_argument(std::string("TrackClassOptions.") + name + "[" +
                                  std::to_string(h) + "]: mean finite and sigma > 0 required");
  }
}

void TrackClassOptions::Check() const {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0)
      throw std::invalid_argument(std::string("TrackClassOptions.") + name +
                                  " must be finite and > 0");
  };
  for (double p : prior) positive(p, "prior");
  positive(correlation_time_s, "correlation_time_s");
  positive(memory_s, "memory_s");
  positive(size_noise_log, "size_noise_log");
  positive(size_noise_px, "size_noise_px");
  positive(forget_after_s, "forget_after_s");
  positive(camera_max_log_ratio, "camera_max_log_ratio");
  if (!(camera_correlation >= 0 && camera_correlation <= 1))
    throw std::invalid_argument("TrackClassOptions.camera_correlation must be in [0, 1]");
  auto probability = [](double v, const char* name) {
    if (!(v > 0 && v < 1))
      throw std::invalid_argument(std::string("TrackClassOptions.") + name + " must be in (0, 1)");
  };
  probability(min_class_probability, "min_class_probability");
  probability(camera_outlier_probability, "camera_outlier_probability");
  probability(feature_outlier_probability, "feature_outlier_probability");
  log_size.Check("log_size");
  log_speed.Check("log_speed");
  log_height.Check("log_height");
  climb.Check("climb");
}

void DecideTrackClass(const ClassVector& p, double min_probability, TargetClass* target_class,
                      double* class_score) {
  int best = 0;
  for (int h = 1; h < kOther; ++h)
    if (p[h] > p[best]) best = h;
  if (p[best] >= min_probability) {
    *target_class = static_cast<TargetClass>(best);
    *class_score = p[best];
  } else {
    *target_class = TargetClass::kUnknown;
    *class_score = 1.0 - p[best];
  }
}

TrackClassFusion::TrackClassFusion(std::shared_ptr<const Rig> rig, const TrackClassOptions& options)
    : rig_(std::move(rig)), options_(options) {
  if (!rig_) throw std::invalid_argument("TrackClassFusion: no rig");
  options_.Check();
  double total = 0;
  for (double p : options_.prior) total += p;
  for (int h = 0; h < kNumTargetClasses; ++h) log_prior_[h] = std::log(options_.prior[h] / total);
  bool any = false;
  for (const RigCamera& cam : rig_->cameras) {
    if (!cam.world_from_cam) continue;
    const double z = cam.world_from_cam->translation.z();
    ground_z_ = any ? std::min(ground_z_, z) : z;
    any = true;
  }
}

const Observation2d* TrackClassFusion::Row(const FrameCandidates& candidates,
                                           const ViewRef& view) const {
  const int c = view.camera_index, k = view.candidate_index;
  if (c < 0 || c >= static_cast<int>(candidates.rows.size()) ||
      c >= static_cast<int>(candidates.pixels.size()))
    return nullptr;
  const auto& rows = candidates.rows[c];
  // Rows that do not match the pixels (a caller edited one list) say nothing.
  if (rows.size() != candidates.pixels[c].size() || k < 0 || k >= static_cast<int>(rows.size()))
    return nullptr;
  return &rows[k];
}

bool TrackClassFusion::LogSize(const TrackState& track, const ViewRef& view,
                               const Observation2d& row, double* log_size,
                               double* noise_var) const {
  if (!row.HasBox() || view.camera_index >= static_cast<int>(rig_->cameras.size())) return false;
  const RigCamera& cam = rig_->cameras[view.camera_index];
  const double box_px = std::max(row.w, row.h);
  if (!cam.world_from_cam || !(box_px > 0)) return false;
  const Eigen::Vector2d centre(row.x, row.y);
  double across = 0, down = 0;
  if (!PixelAngle(cam.camera, centre - Eigen::Vector2d(0.5 * row.w, 0),
                  centre + Eigen::Vector2d(0.5 * row.w, 0), &across) ||
      !PixelAngle(cam.camera, centre - Eigen::Vector2d(0, 0.5 * row.h),
                  centre + Eigen::Vector2d(0, 0.5 * row.h), &down))
    return false;
  const Eigen::Vector3d to_target = track.position - cam.world_from_cam->translation;
  const double range = to_target.norm();
  const double size_m = std::max(across, down) * range;
  if (!(size_m > 0) || !std::isfinite(size_m)) return false;
  const Eigen::Vector3d u = to_target / range;
  const double range_var = u.dot(track.position_covariance * u);
  const double px = options_.size_noise_px / box_px;
  *log_size = std::log(size_m);
  *noise_var = options_.size_noise_log * options_.size_noise_log + px * px +
               std::max(0.0, range_var) / (range * range);
  return true;
}

ClassVector TrackClassFusion::FrameEvidence(const TrackState& track,
                                            const std::vector<ViewRef>& views,
                                            const FrameCandidates& candidates, TimeNs now,
                                            CameraMemories* memories, bool* classified) const {
  ClassVector l{};
  // Per-camera classes: each camera's capped log-likelihood ratios, summed
  // over the cameras and discounted for their correlation.
  ClassVector camera{};
  int num_cameras = 0;
  double size_sum = 0, size_var_sum = 0;
  int num_sizes = 0;
  const double e = options_.camera_outlier_probability;
  for (const ViewRef& v : views) {
    const Observation2d* row = Row(candidates, v);
    if (row == nullptr) continue;
    if (row->HasClass()) {
      const ClassVector* ratio = nullptr;
      ClassVector fresh;
      if (HasEvidence(*row)) {
        fresh = CameraLogRatio(CandidateProbabilities(*row), e, options_.camera_max_log_ratio);
        ratio = &fresh;
        if (memories != nullptr) (*memories)[v.camera_index] = {fresh, now};
      } else if (memories != nullptr) {
        // A tracklet without evidence yet: the camera's earlier word on
        // this track, faded by its age.
        const auto it = memories->find(v.camera_index);
        if (it != memories->end()) {
          const double age = std::max(0.0, NsToSeconds(now - it->second.time));
          const double fade = std::exp(-age / options_.memory_s);
          for (int h = 0; h < kNumTargetClasses; ++h) fresh[h] = fade * it->second.log_ratio[h];
          ratio = &fresh;
        }
      }
      if (ratio != nullptr) {
        Add(&camera, *ratio);
        ++num_cameras;
      }
    }
    double log_size = 0, var = 0;
    if (LogSize(track, v, *row, &log_size, &var)) {
      size_sum += log_size;
      size_var_sum += var;
      ++num_sizes;
    }
  }
  *classified = num_cameras > 0;
  if (num_cameras > 0) {
    const double samples = 1.0 + (num_cameras - 1) * options_.camera_correlation;
    for (int h = 0; h < kNumTargetClasses; ++h) l[h] += camera[h] / samples;
  }
  // 3D evidence. Sizes of the views averaged (the same noise sources).
  const double f = options_.feature_outlier_probability;
  if (num_sizes > 0)
    Add(&l,
        FeatureLogLikelihood(options_.log_size, size_sum / num_sizes, size_var_sum / num_sizes, f));
  const double speed = track.velocity.norm();
  const Eigen::Vector3d along = speed > 1e-6 ? Eigen::Vector3d(track.velocity / speed)
                                             : Eigen::Vector3d(1, 1, 1).normalized();
  const double speed_var = std::max(0.0, along.dot(track.velocity_covariance * along));
  Add(&l, FeatureLogLikelihood(options_.log_speed, std::log1p(speed),
                               speed_var / ((1 + speed) * (1 + speed)), f));
  const double height = std::max(0.0, track.position.z() - ground_z_);
  Add(&l, FeatureLogLikelihood(
              options_.log_height, std::log1p(height),
              std::max(0.0, track.position_covariance(2, 2)) / ((1 + height) * (1 + height)), f));
  Add(&l, FeatureLogLikelihood(options_.climb, track.velocity.z(),
                               std::max(0.0, track.velocity_covariance(2, 2)), f));
  return l;
}

ClassVector TrackClassFusion::Probabilities(TrackId id) const {
  const auto it = states_.find(id);
  if (it != states_.end()) return it->second.probabilities;
  ClassVector p{};
  for (int h = 0; h < kNumTargetClasses; ++h) p[h] = std::exp(log_prior_[h]);
  return p;
}

void TrackClassFusion::Update(const FrameCandidates& candidates,
                              const std::vector<LocalizedPoint>& points,
                              std::vector<TrackState>* tracks) {
  const TimeNs now = candidates.time;
  // A frame's evidence weighs the time since the previous frame set (after
  // a gap in a track's evidence no more: one frame is one frame).
  const double tau = options_.correlation_time_s;
  const double weight =
      started_ ? std::min(std::max(0.0, NsToSeconds(now - last_time_)), tau) / tau : 0.0;
  for (TrackState& track : *tracks) {
    auto [it, inserted] = states_.try_emplace(track.id);
    State& s = it->second;
    if (inserted) s.evidence_time = now;
    s.seen_time = now;
    const std::vector<ViewRef>* views = nullptr;
    if (track.assigned_point >= 0 && track.assigned_point < static_cast<int>(points.size()))
      views = &points[track.assigned_point].views;
    else if (track.bearing_update)
      views = &track.bearing_views;
    const double dt = std::max(0.0, NsToSeconds(now - s.evidence_time));
    const double decay = std::exp(-dt / options_.memory_s);
    ClassVector log_posterior = log_prior_;
    if (views != nullptr && !views->empty()) {
      bool classified = false;
      const ClassVector l = FrameEvidence(track, *views, candidates, now, &s.cameras, &classified);
      s.classified |= classified;
      for (int h = 0; h < kNumTargetClasses; ++h)
        s.log_evidence[h] = decay * s.log_evidence[h] + weight * l[h];
      s.evidence_time = now;
      Add(&log_posterior, s.log_evidence);
    } else {
      // Coasting: no evidence, the old one fades.
      for (int h = 0; h < kNumTargetClasses; ++h) log_posterior[h] += decay * s.log_evidence[h];
    }
    const double top = *std::max_element(log_posterior.begin(), log_posterior.end());
    double total = 0;
    for (int h = 0; h < kNumTargetClasses; ++h) total += std::exp(log_posterior[h] - top);
    for (int h = 0; h < kNumTargetClasses; ++h)
      s.probabilities[h] = std::exp(log_posterior[h] - top) / total;
    if (s.classified) {
      DecideTrackClass(s.probabilities, options_.min_class_probability, &track.target_class,
                       &track.class_score);
    } else {
      track.target_class = TargetClass::kUnknown;
      track.class_score = 1.0;
    }
  }
  const TimeNs forget = SecondsToNs(options_.forget_after_s);
  for (auto it = states_.begin(); it != states_.end();)
    it = now - it->second.seen_time > forget ? states_.erase(it) : std::next(it);
  last_time_ = now;
  started_ = true;
}

}  // namespace skywatch
