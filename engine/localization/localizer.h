#pragma once
// Cross-camera association and 3D localisation of one synchronised frame set
// (docs/localization.md).
//
// Input: the 2D candidates of every camera (raw pixels; false ones among
// them). Output: one LocalizedPoint per target seen consistently by >= 2
// cameras, each candidate used at most once. Candidates without a consistent
// partner (birds, noise, targets seen by one camera) are dropped, as are
// points that fail the false-target checks (airspace, ground, range,
// residuals).
//
//   Localizer localizer(rig, options);   // rig must have every pose
//   for each frame set:
//     std::vector<LocalizedPoint> points = localizer.Localize(frame, t, candidates);
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"
#include "engine/localization/false_candidate_rate.h"
#include "engine/localization/localized_point.h"
#include "engine/localization/miss_rate_estimator.h"
#include "engine/localization/pixel_noise_estimator.h"
#include "engine/localization/predicted_target.h"

namespace skywatch {

struct LocalizerOptions {
  // Standard deviation of a candidate's pixel position, per axis. With
  // estimate_pixel_sigma (the default) it is the prior of each camera's
  // online estimate from the reprojection residuals of the located points
  // (docs/localization.md, "Per-camera pixel noise"); false: used as given.
  // With pixel_sigma_is_floor (the default) it is also the estimate's least
  // value (it replaces pixel_noise.min_sigma_px when larger): a noisier
  // camera's sigma rises, a sharper one's stays at pixel_sigma_px, because
  // the tracker's constant-velocity process noise is tuned to points of at
  // least that noise (docs/localization.md, "Floor").
  double pixel_sigma_px = 0.5;
  bool estimate_pixel_sigma = true;
  bool pixel_sigma_is_floor = true;
  PixelNoiseOptions pixel_noise;
  // Pairwise epipolar gate: chi-square (1 dof) quantile of the Sampson-like
  // angular epipolar error.
  double pair_gate_probability = 0.9999;
  // Multi-view check: chi-square (2n - 3 dof) quantile of the reprojection
  // error of the refined point.
  double point_gate_probability = 0.999;
  // Extra bound on the reprojection RMS (pixels); +inf disables it.
  double max_reproj_rms_px = std::numeric_limits<double>::infinity();
  // Airspace volume (world frame, axis-aligned); points outside are rejected.
  Eigen::Vector3d airspace_min =
      Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d airspace_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  // Points with z below ground_z + min_height_above_ground_m are rejected
  // (world z up). -inf disables it (e.g. a self-calibrated reference frame).
  double ground_z = -std::numeric_limits<double>::infinity();
  double min_height_above_ground_m = 0.0;
  // Distance from the nearest camera centre that uses the point.
  double min_range_m = 0.5;
  double max_range_m = std::numeric_limits<double>::infinity();
  // Negative evidence for two-view points (the only ones chance
  // coincidences of clutter produce at a noticeable rate): a two-view point
  // that m other cameras should also see is kept only if
  // miss_probability^m >= min_two_view_miss_likelihood. With the defaults a
  // two-view point may be missed by at most one other camera that sees it.
  // Set min_two_view_miss_likelihood = 0 to disable.
  double miss_probability = 0.1;
  double min_two_view_miss_likelihood = 0.02;
  // Track-aided negative evidence: a two-view point inside a prediction's 3D
  // gate (a confirmed track's target expected there) has prior odds
  // `track_prior_odds` times those of a fresh two-view hypothesis, so it is
  // kept when track_prior_odds * prod(miss) >= min_two_view_miss_likelihood
  // (docs/localization.md). 1 disables the prior.
  double track_prior_odds = 50.0;
  // Per-camera miss probability estimated online (docs/localization.md):
  // each Localize with predictions counts, for every prediction inside a
  // camera's view, whether that camera had a candidate in its gate, and the
  // negative-evidence test then uses the camera's estimate; miss_probability
  // is the prior. false: miss_probability is used as given.
  bool estimate_miss_probability = true;
  MissRateOptions miss_rate;
  // False-candidate rate (docs/localization.md): min_two_view_miss_likelihood
  // holds for cameras with false_candidate_rate false candidates per frame
  // set (the simulator presets' clutter). A chance two-view coincidence
  // needs a free candidate in both cameras, so with
  // estimate_false_candidate_rate the threshold of a pair of cameras is
  // scaled by min(1, f_a f_b / false_candidate_rate^2), f the cameras'
  // online estimates of their candidates per frame set that no point
  // explains: a scene cleaner than that keeps two-view points that the
  // other cameras missed; a more cluttered one is held to the threshold.
  double false_candidate_rate = 0.2;
  bool estimate_false_candidate_rate = true;
  FalseCandidateRateOptions false_candidates;
  // More candidates than this in one camera: the extra ones (last in the
  // input) are ignored, which bounds the work per frame.
  int max_candidates_per_camera = 64;
  // Track-aided association (Localize with predictions): a candidate is in
  // a prediction's angular gate when the chi-square (2 dof) of its bearing
  // to the predicted one, with both covariances, is below this quantile; a
  // point is consistent with a prediction below the 3-dof quantile.
  double prediction_gate_probability = 0.999;
  // Merged blobs (track-aided): a camera's candidate that is the nearest in
  // the gates of two predictions whose bearings from that camera are within
  // this angle of each other is most likely both UAVs seen as one blob, its
  // centre between them; it is left out of every point (the other cameras
  // locate each UAV) and stays an unused candidate. 0 disables. 40 mrad:
  // about 13 px of a 1024 px 170-degree fisheye, two small UAVs' blobs and
  // the detector's merge gap (docs/localization.md, "Merged blobs"). The
  // angle is widened by the candidate's half size when it has a box (a blob
  // as large as the pair covers both).
  double merged_blob_radius_rad = 0.04;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Candidates of one frame set: pixels[c] are camera c's (index in the rig).
// rows[c][k], when present (MakeFrameCandidates fills it; empty for callers
// that only have pixels), is the row pixels[c][k] came from: its box and
// per-camera class, which the localiser ignores and the tracker's class
// fusion reads (engine/tracking/track_class.h).
struct FrameCandidates {
  FrameIndex frame = 0;
  TimeNs time = 0;
  std::vector<std::vector<Eigen::Vector2d>> pixels;
  std::vector<std::vector<Observation2d>> rows;
};

class Localizer {
 public:
  // Throws std::invalid_argument if a camera has no pose or options are bad.
  // The rig is shared, never changed (FrameFusion and SurveillancePipeline
  // hand the same one down); the `const Rig&` form keeps a copy.
  Localizer(std::shared_ptr<const Rig> rig, const LocalizerOptions& options = LocalizerOptions());
  Localizer(const Rig& rig, const LocalizerOptions& options = LocalizerOptions());

  // pixels.size() must equal the number of cameras (std::invalid_argument).
  std::vector<LocalizedPoint> Localize(const FrameCandidates& candidates) const;
  // Track-aided: `predictions` (e.g. confirmed tracks predicted to this
  // frame's time) seed one hypothesis each from the candidates in their
  // angular gates, and hypotheses consistent with a prediction are selected
  // before the others (docs/tracking.md). No predictions: same as above.
  // With estimate_miss_probability, the predictions also update the
  // per-camera miss estimate used from the next frame set on.
  std::vector<LocalizedPoint> Localize(const FrameCandidates& candidates,
                                       const std::vector<PredictedTarget>& predictions) const;

  const LocalizerOptions& options() const { return options_; }
  // The miss probability per camera (rig order) the negative-evidence test
  // uses now: the online estimate, or miss_probability before any
  // observation (or when estimate_miss_probability is false).
  std::vector<double> MissProbabilities() const { return miss_rate_.MissProbabilities(); }
  // The pixel sigma per camera (rig order) the next Localize uses: the
  // online estimate, or pixel_sigma_px before any located point (or when
  // estimate_pixel_sigma is false).
  std::vector<double> PixelSigmas() const;
  // The false-candidate rate per camera (candidates per frame set that no
  // point explained): the online estimate, or false_candidate_rate.
  std::vector<double> FalseCandidateRates() const;

 private:
  struct Impl;
  std::shared_ptr<const Rig> rig_;  // never null
  LocalizerOptions options_;
  std::vector<Rigid3d> world_from_cam_;
  double pair_gate_chi2_ = 0.0;
  std::vector<double> point_gate_chi2_;   // by number of views
  double prediction_bearing_chi2_ = 0.0;  // 2 dof
  double prediction_point_chi2_ = 0.0;    // 3 dof
  // Updated by Localize (the miss rate only with predictions): the only
  // state kept across frame sets (so a Localizer, like a Tracker, serves one
  // stream on one thread).
  mutable MissRateEstimator miss_rate_;
  mutable PixelNoiseEstimator pixel_noise_;
  mutable FalseCandidateRateEstimator false_candidates_;
};

}  // namespace skywatch
