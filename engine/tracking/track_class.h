#pragma once
// The class of a 3D track (issue 18, spec "Target classes";
// docs/tracking.md "Track class"): drone, bird, aircraft or unknown, with
// the probability of that class, fused over the track's cameras and frames
// from
//  - the per-camera class evidence of the candidates the track was made of
//    this frame (its point's views, or its single-view bearings): each
//    candidate's tracklet probabilities (engine/classification), and
//  - 3D evidence a single camera does not have: physical size (the
//    candidate's angular box size x range), speed, height above the
//    cameras and climb rate, each a class-conditional normal likelihood
//    (TrackClassOptions: the parameters and why).
// Cameras: each camera's evidence is its calibrated log-likelihood ratio
// (its probabilities read with an outlier floor), centred on its most
// likely hypothesis and capped at camera_max_log_ratio, so one camera moves
// no pair of hypotheses by more than the cap a sample; the m cameras of a
// frame are summed and divided by 1 + (m - 1) rho (camera_correlation: m
// views of one target count as m / (1 + (m - 1) rho) independent samples).
// A camera whose tracklet has no evidence yet (a tracklet just restarted)
// speaks with what its previous tracklets of this track said, faded like
// the track's evidence: a tracklet break does not reset the track's class.
// One mechanism: per hypothesis (drone, bird, aircraft, other) a log-evidence
// L accumulated as L <- exp(-dt / memory_s) L + min(df, tau) / tau * l, with
// l the frame's log-likelihoods, dt the time since the track's last
// evidence, df the frame interval and tau the correlation time (evidence
// within tau of each other is one sample, not many); the probabilities are
// softmax(ln prior + L). So the class settles in about a correlation time,
// holds at most memory_s / tau samples' confidence, and changes when the
// evidence does. A track that has never had a classified candidate is
// unknown with score 1 (nothing speaks for a named class): a site without
// classifier reports every track unknown, as before the class existed.
//
// Runs after Tracker::Update in FrameFusion::Track; one per stream, one
// thread, like the tracker.
#include <array>
#include <map>
#include <memory>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/target_class.h"
#include "engine/localization/localized_point.h"
#include "engine/localization/localizer.h"
#include "engine/tracking/tracker.h"

namespace skywatch {

// Per hypothesis, indexed like TargetClass: drone, bird, aircraft, and in
// unknown's place "other" (the classifier's clutter; anything else).
using ClassVector = std::array<double, kNumTargetClasses>;

// A class-conditional model of one 3D feature: normal in the feature's
// variable, mean and standard deviation per hypothesis.
struct FeatureModel {
  ClassVector mean{};
  ClassVector sigma{};
  void Check(const char* name) const;  // std::invalid_argument naming the field
};

struct TrackClassOptions {
  ClassVector prior = {0.25, 0.25, 0.25, 0.25};  // normalised by Check's user, > 0
  // Evidence less than this apart is one sample (a tracklet's features span
  // 1 s, the filter's velocity is smoothed over about as long).
  double correlation_time_s = 1.0;
  // Forgetting time constant: the class follows evidence that changes, and
  // holds at most memory_s / correlation_time_s samples' confidence.
  double memory_s = 3.0;
  // A named class is reported at this probability or more, otherwise
  // unknown (as the per-camera Decide).
  double min_class_probability = 0.5;
  // A candidate's class probabilities are read as (1 - e) p + e / 4: the
  // per-camera classifier is wrong often enough (docs/classification.md:
  // 0.5-0.6 of detected drones called drone) that one camera's call must
  // not be certain (at most ln(37) = 3.6 nats a sample).
  double camera_outlier_probability = 0.1;
  // One camera's log-likelihood ratio between any two hypotheses is capped
  // at this (nats a sample): a camera sure of bird cannot outweigh two that
  // call drone at p >= 0.6 (1.0 nats each against 0.2 bird; docs/tracking.md
  // "Track class").
  double camera_max_log_ratio = 2.0;
  // Correlation of the cameras' errors on one target (the same target, the
  // same features, other angles and backgrounds): m views are m / (1 + (m -
  // 1) rho) samples; 1 is their mean (one sample), 0 independent views.
  double camera_correlation = 0.5;
  // Each named class's feature density is (1 - e) its own + e other's: a
  // bird that hovers a moment, a drone flying like a bird, cost at most
  // about ln(1/e) a sample, not the normal's tail.
  double feature_outlier_probability = 0.02;

  // Physical size, ln(metres) of the larger side: drones 0.2-2 m (mean
  // 0.63 m, +-2 sigma = 0.2-2.0 m), birds 0.1-1.5 m wingspan (0.39 m,
  // 0.10-1.5), aircraft 8-70 m (24 m, 8-72), other anything (1 m, sigma
  // e^2.5).
  FeatureModel log_size{{-0.46, -0.94, 3.17, 0.0}, {0.58, 0.68, 0.55, 2.5}};
  // Size measurement noise in ln units: sqrt(size_noise_log^2 +
  // (size_noise_px / box px)^2 + (range sigma / range)^2): the detector's
  // box of a blob of a few pixels is a pixel or two larger than the target
  // (blur, threshold), and the range is the track's.
  double size_noise_log = 0.35;
  double size_noise_px = 1.0;
  // Speed, ln(1 + |v| / (1 m/s)): drones hover or cruise to 25 m/s (mean
  // 5 m/s, +-2 sigma: 0-36 m/s), birds fly 5-30 m/s and do not hover
  // (12.5 m/s, 4.5-32), aircraft 20-250 m/s (60 m/s, 18-200), other anything.
  FeatureModel log_speed{{1.8, 2.6, 4.1, 2.0}, {0.9, 0.45, 0.6, 2.0}};
  // Height above the lowest camera, ln(1 + h / (1 m)) (world z up): drones
  // and birds mostly below 150 m (drones 40 m, 6-250 m; birds 30 m,
  // 3-220 m), aircraft far above (600 m, 80 m - 4.4 km).
  FeatureModel log_height{{3.7, 3.4, 6.4, 3.5}, {0.9, 1.0, 1.0, 2.5}};
  // Climb rate vz, m/s: drones and birds fly mostly level (a drone climbs
  // faster at take-off, but one normal per class cannot say "mostly level,
  // sometimes fast" without favouring birds for every level flight: the
  // same sigma), aircraft climb and descend faster.
  FeatureModel climb{{0.0, 0.0, 0.0, 0.0}, {2.0, 2.0, 5.0, 8.0}};

  // Class state of a track not reported for this long is forgotten.
  double forget_after_s = 10.0;

  void Check() const;  // std::invalid_argument naming the field
};

// The named class of probabilities `p` (indexed like ClassVector) under
// the rule: the most probable of drone, bird and aircraft when it has at
// least `min_probability`, else unknown with score 1 - its probability.
void DecideTrackClass(const ClassVector& p, double min_probability, TargetClass* target_class,
                      double* class_score);

class TrackClassFusion {
 public:
  // Throws std::invalid_argument if options.Check() fails or the rig is null.
  TrackClassFusion(std::shared_ptr<const Rig> rig, const TrackClassOptions& options = {});

  // Fuses this frame's evidence of every reported track (`tracks`, from
  // Tracker::Update on these candidates and points) and sets their
  // target_class and class_score.
  void Update(const FrameCandidates& candidates, const std::vector<LocalizedPoint>& points,
              std::vector<TrackState>* tracks);

  // The probabilities (drone, bird, aircraft, other) of a track as last
  // reported; the prior for a track without state.
  ClassVector Probabilities(TrackId id) const;

  // What a track remembers of each camera's class evidence: the camera's
  // last log-likelihood ratios with evidence and their time, by camera index.
  struct CameraMemory {
    ClassVector log_ratio{};
    TimeNs time = 0;
  };
  using CameraMemories = std::map<int, CameraMemory>;

  // This frame's log-likelihoods of one track seen through `views` (the
  // point's or the bearings' candidates) at `now`; `classified` is set when
  // a camera said something (its candidate's tracklet had evidence, or a
  // previous tracklet of this camera did: `memories`, updated, may be null).
  ClassVector FrameEvidence(const TrackState& track, const std::vector<ViewRef>& views,
                            const FrameCandidates& candidates, TimeNs now, CameraMemories* memories,
                            bool* classified) const;

  const TrackClassOptions& options() const { return options_; }

 private:
  struct State {
    ClassVector log_evidence{};
    TimeNs evidence_time = 0;  // of the last evidence added
    TimeNs seen_time = 0;      // last reported
    bool classified = false;   // has had a classified candidate
    ClassVector probabilities{};
    CameraMemories cameras;
  };
  // The candidate row of a view, or null when the set carries no rows.
  const Observation2d* Row(const FrameCandidates& candidates, const ViewRef& view) const;
  // ln(metres) of the candidate's box at the track's range, with its
  // noise variance; false when it has no box or cannot be unprojected.
  bool LogSize(const TrackState& track, const ViewRef& view, const Observation2d& row,
               double* log_size, double* noise_var) const;

  std::shared_ptr<const Rig> rig_;
  TrackClassOptions options_;
  ClassVector log_prior_{};
  double ground_z_ = 0.0;  // the lowest camera centre's z
  std::map<TrackId, State> states_;
  TimeNs last_time_ = 0;
  bool started_ = false;
};

}  // namespace skywatch
