#pragma once
// Multi-target 3D tracker: one kinematic Kalman filter per UAV, chi-square
// gating with the localised points' covariances, global (Hungarian)
// assignment per frame, an M-of-N life cycle with coasting, and motion
// constraints (maximum speed / acceleration per class, static ghosts,
// implausible jumps). See docs/tracking.md.
//
// Plug-in: wherever the per-frame LocalizedPoints are produced,
//   Tracker tracker(options);
//   for each frame set: auto confirmed = tracker.Update(frame, time, points);
// and, before associating the next frame, `tracker.Predict(next_time)` gives
// the predicted confirmed tracks to project into the cameras
// (track_projection.h).
//
// Files: tracker.cc (a frame's steps in order, the point updates, the
// queries), tracker_options.cc (the options' checks), tracker_association.cc
// (gating, clusters, the Hungarian assignment, ambiguity holds),
// tracker_bearings.cc (single-view updates), tracker_life_cycle.cc (track
// start, score, static ghosts, confirmation, continuation, deletion).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/observation.h"
#include "engine/core/types.h"
#include "engine/geometry/assignment.h"
#include "engine/localization/localized_point.h"
#include "engine/localization/predicted_target.h"
#include "engine/tracking/motion_model.h"

namespace skywatch {

// Kinematics of one kind of UAV (multirotor, fixed wing, ...).
struct MotionClassOptions {
  std::string name = "multirotor";
  double max_speed_mps = 30.0;
  double max_accel_mps2 = 12.0;
  // Process noise: white acceleration PSD (m^2/s^3) for the CV model, white
  // jerk PSD (m^2/s^5) for the CA model.
  double accel_noise_psd = 3.0;
  double jerk_noise_psd = 10.0;
  void Check() const;  // throws std::invalid_argument naming the field
};

struct TrackerOptions {
  MotionModel motion_model = MotionModel::kConstantVelocity;
  std::vector<MotionClassOptions> classes = {MotionClassOptions{}};
  int default_class = 0;  // class given to new tracks

  // Mahalanobis gate on the position innovation (chi-square, 3 dof).
  // 16.27 = 99.9 %.
  double gate_chi2 = 16.27;
  // Kinematic bounds are checked this many standard deviations wide.
  double kinematic_sigmas = 3.0;
  // Added to every point covariance (isotropic), m. Guards against
  // over-confident localisation.
  double min_point_sigma_m = 0.02;

  // Life cycle. Confirmation rule (docs/tracking.md, "Life cycle"):
  // kScore (default) is a sequential likelihood-ratio test (track score):
  // each point assigned to a track adds the log-likelihood ratio "the
  // track's target" against "a false point in its gate",
  //   ln(P_D N(nu; 0, S) / (p_false(views) / V_gate)),
  // V_gate the volume of the chi-square gate (so the score does not depend
  // on how precise the points are, only on how well they fit), and each
  // frame without a point adds ln(1 - P_D). A tentative track is confirmed
  // when its score reaches confirm_score and deleted when it falls below
  // delete_score. kMOfN confirms after confirm_hits updates within the last
  // confirm_window frames. A confirmed track coasts without points for up to
  // max_coast_s and is reported while coasting for up to report_coast_s.
  enum class Confirmation { kScore, kMOfN };
  Confirmation confirmation = Confirmation::kScore;
  double detection_probability = 0.9;  // P_D of a point for a real target
  // Probability that a false point (clutter, ghost triangulation) built
  // from two views falls in a track's gate in one frame; each further view
  // multiplies it by false_point_view_factor (a false point that a third
  // camera confirms is rare). Defaults: a two-view track needs ~9 points,
  // a three-view one 4.
  double false_point_probability = 0.02;
  double false_point_view_factor = 2e-5;
  // The false-point probability of a point is scaled by the localiser's
  // measure of the clutter in its cameras, LocalizedPoint::clutter_scale
  // (min(1, f_a f_b / f0^2) from the online false-candidate rates; 1 before
  // any frame set and for points not from a Localizer), floored at
  // min_clutter_scale: a clean scene confirms a two-view track in fewer
  // points, a cluttered one as before (docs/tracking.md). 1 disables it.
  double min_clutter_scale = 0.01;
  double confirm_score = 40.0;
  double delete_score = -6.0;
  int confirm_hits = 8;
  int confirm_window = 10;
  double max_coast_s = 1.5;
  double report_coast_s = 0.5;
  // A tentative track is dropped after this long without a point.
  double tentative_max_coast_s = 0.2;

  // Ambiguity (crossings, merged points): when the best joint assignment
  // beats the best one that denies an established track its point by less
  // than ambiguity_margin (negative log-likelihood units; 0 disables), the
  // track is held on its prediction instead of updated, for at most
  // ambiguity_max_hold_s since its last update.
  double ambiguity_margin = 4.0;
  double ambiguity_max_hold_s = 0.5;

  // Static ghosts (fixed lights, reflections): a track that has never moved
  // since its birth and whose points are consistent with one fixed point is
  // not confirmed; once it has existed for static_window_s it is classified
  // static and never reported, but kept so that its points do not seed new
  // tracks. A track has moved when (a) its filtered position is more than
  // static_radius_m from its first point and that displacement is
  // significant (static_chi2, 3 dof), or (b) the scatter of its points
  // around their weighted mean, over at most static_window_s, is
  // inconsistent with their covariances (chi-square with 3 (n-1) dof above
  // its static_consistency_probability quantile, and above
  // static_min_scatter_ratio times its dof, a margin for a localiser that
  // understates its noise): a hovering drone wanders, a fixed light does
  // not. Once moved, a track is never a ghost again (a drone that flies in
  // and hovers stays confirmed).
  bool suppress_static = true;
  double static_radius_m = 1.0;
  double static_chi2 = 16.27;
  double static_consistency_probability = 0.999999;
  double static_min_scatter_ratio = 3.0;
  double static_window_s = 3.0;

  // Single-view (bearing-only) updates (docs/tracking.md, "Single-view
  // (bearing-only) updates"): a confirmed track that got no point this frame
  // takes at most one bearing per camera from the candidates no point used,
  // when it is inside the chi-square gate (2 dof) of the predicted bearing
  // and one-to-one among the tracks competing for that camera's candidates.
  // It is updated by an EKF and stays reported, but is not a point (no
  // confirmation, no new tracks). Bound against clutter keeping a lost
  // track alive: no bearing is taken once the predicted position sigma
  // along the camera's ray exceeds bearing_max_along_ray_sigma_m (a bearing
  // says nothing about the range, which is only predicted), and a track
  // last supported by a bearing is not reported once its predicted sigma
  // along that ray exceeds it (its position is no longer known well enough
  // to report, even within report_coast_s). The candidate's
  // bearing covariance is floored by min_bearing_sigma_rad per axis.
  bool bearing_updates = true;
  double bearing_gate_chi2 = 13.82;  // 99.9 % of chi-square, 2 dof
  double bearing_max_along_ray_sigma_m = 1.5;
  double min_bearing_sigma_rad = 5e-4;
  // Merged blobs: a bearing is not taken when another confirmed track that
  // has no candidate of its own in this camera (missed, or merged into this
  // very blob) is predicted within this angle of the candidate: the centre
  // of a blob of two UAVs lies anywhere between them (the detector merges
  // regions a few pixels apart; 40 mrad = 14 px at 360 px/rad), widened by
  // the candidate's half size (BearingObservation::half_size_rad).
  double bearing_merge_radius_rad = 0.04;
  // Merged blobs shared (docs/tracking.md "Near-collisions: merged blobs
  // shared"): confirmed tracks predicted within bearing_merge_radius_rad of
  // each other in a camera, no one of them with a candidate of its own
  // there, and exactly one unused candidate there whose blob covers every
  // one of their predicted bearings (its half size plus each one's gate
  // radius; a candidate without a box counts as a point) are two UAVs seen
  // as one blob. The tracks without a point are updated as one by that
  // bearing (the bearing of their mean state, the group's spread added to
  // its covariance; one gain and one correction for all, UpdateGroup): the
  // blob moves the group, not the tracks apart, so identities go on by
  // their own motion. false: such tracks coast (as before).
  bool share_merged_blobs = true;

  // Initial velocity sigma per axis = factor * class max speed.
  double init_velocity_sigma_factor = 0.5;
  // Initial acceleration sigma per axis (CA model) = factor * max accel.
  double init_accel_sigma_factor = 0.5;

  void Check() const;  // throws std::invalid_argument naming the field
};

enum class TrackStatus {
  kTentative,  // not yet confirmed (never reported by Update)
  kConfirmed,  // updated by a point this frame
  kCoasting,   // confirmed, no point this frame (predicted, or updated by bearings)
  kStatic,     // classified as a static ghost (never reported by Update)
};
const char* TrackStatusName(TrackStatus status);  // "tentative", ...

struct TrackState {
  TrackId id = -1;  // stable; assigned at confirmation (-1 while tentative)
  TrackStatus status = TrackStatus::kTentative;
  int class_index = 0;
  FrameIndex frame = 0;  // frame of this report
  TimeNs time = 0;
  TimeNs last_update_time = 0;  // time of the last point assigned
  bool bearing_update = false;  // coasting, but updated by single-view bearings this frame
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();  // m^2
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();  // (m/s)^2
  int num_updates = 0;
  double score = 0.0;       // confirmation score (log-likelihood ratio)
  int assigned_point = -1;  // index into this frame's points, or -1
  // The candidates of this frame's single-view updates (camera, candidate),
  // empty unless bearing_update.
  std::vector<ViewRef> bearing_views;
  // The target class (spec "Target classes") from the class fusion of
  // FrameFusion (track_class.h): drone, bird, aircraft or unknown, and the
  // probability of that class (for unknown: 1 - the largest named class's;
  // 1 when the track has had no per-camera class evidence). The Tracker
  // itself leaves them at unknown, 1.
  TargetClass target_class = TargetClass::kUnknown;
  double class_score = 1.0;
  // Near-collisions: the other confirmed tracks whose UAVs this track's UAV
  // is merged with this frame (one blob shared in a camera, or one point
  // held for all of them), sorted; empty otherwise. While merged,
  // position_covariance also holds the group's spread (the covariance of
  // the merged tracks' positions about their mean): which of them is where
  // inside the blob is not measured (docs/tracking.md).
  std::vector<TrackId> merged_with;
};

// tracks.csv row of a reported state.
TrackRow ToTrackRow(const TrackState& state);

// A confirmed track predicted to some time: what the localisation stage
// projects into the cameras to help associate a crowded frame.
struct TrackPrediction {
  TrackId id = -1;
  TrackStatus status = TrackStatus::kConfirmed;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();  // incl. process noise
};

// Predictions as the localiser's hints for track-aided association
// (Localizer::Localize(candidates, predictions), docs/tracking.md): every
// producer of 3D tracks calls `Localize(set, ToPredictedTargets(
// tracker.Predict(set.time)))` before `tracker.Update(...)`.
std::vector<PredictedTarget> ToPredictedTargets(const std::vector<TrackPrediction>& predictions);

// A 2D candidate that no 3D point used this frame, as a bearing from its
// camera (world frame): what a single-view update offers the confirmed
// tracks. Built from the localiser's unused candidates (frame_fusion.h).
struct BearingObservation {
  int camera = -1;     // index into Rig::cameras
  int candidate = -1;  // index into that camera's candidates this frame
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();      // camera centre, m, world
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit, world
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of direction, rad^2 (rank 2)
  // Half the candidate's larger box side as an angle, rad (0: no box, a
  // point): whether its blob can hold several predicted UAVs.
  double half_size_rad = 0.0;
};

struct TrackerStats {
  std::int64_t frames = 0;
  std::int64_t restarts = 0;  // Restart() calls (a stream's time went back)
  std::int64_t points = 0;
  std::int64_t rejected_points = 0;  // non-finite position / bad covariance
  std::int64_t assigned_points = 0;
  std::int64_t tracks_started = 0;  // tentative tracks created
  std::int64_t tracks_confirmed = 0;
  std::int64_t false_targets = 0;           // dropped for violating the speed limit
  std::int64_t static_ghosts = 0;           // tracks classified static
  std::int64_t kinematic_rejections = 0;    // gated pairs refused by speed/accel bounds
  std::int64_t ambiguous_holds = 0;         // updates skipped as ambiguous
  std::int64_t tracks_continued = 0;        // new tracks handed to a coasting one
  std::int64_t bearing_updates = 0;         // single-view updates applied
  std::int64_t bearing_range_refusals = 0;  // (track, camera) refused: along-ray sigma too large
  std::int64_t bearing_ambiguous = 0;       // bearings not applied: another assignment as good
  std::int64_t merged_bearing_updates = 0;  // single-view updates with a shared merged blob
};

class Tracker {
 public:
  // Throws std::invalid_argument if options.Check() fails.
  explicit Tracker(TrackerOptions options = {});

  // Processes one frame set's points (time must not go backwards: throws
  // std::invalid_argument) and, for the confirmed tracks no point updated,
  // the single-view `bearings` (options.bearing_updates). Returns the
  // reported tracks: confirmed ones, and coasting ones for up to
  // report_coast_s since their last point or bearing, sorted by id.
  std::vector<TrackState> Update(FrameIndex frame, TimeNs time,
                                 const std::vector<LocalizedPoint>& points,
                                 const std::vector<BearingObservation>& bearings = {});

  // Confirmed (and coasting) tracks predicted to `time` (>= the last update
  // time; earlier times return the last estimates). Does not change state.
  std::vector<TrackPrediction> Predict(TimeNs time) const;

  // Every live track, tentative and static ones included, at the last frame.
  std::vector<TrackState> AllTracks() const;

  // Drops every track and forgets the last frame's time, so the next Update
  // may be at any time; ids go on from where they were (a restarted track
  // never reuses an id the store or a client has seen) and the stats keep
  // counting. For a live stream whose clock went back (a camera or host
  // clock step): its tracks' states are on the old time line.
  void Restart();

  // Changes a track's motion class (e.g. once classified). Returns false if
  // no live track has this id.
  bool SetTrackClass(TrackId id, int class_index);

  const TrackerOptions& options() const { return options_; }
  const TrackerStats& stats() const { return stats_; }

 private:
  struct Track {
    TrackId id = -1;                               // -1 until confirmed
    TrackStatus status = TrackStatus::kTentative;  // never kCoasting here
    int class_index = 0;
    KinematicState posterior;  // at update_time
    TimeNs update_time = 0;
    // Last time a point supported the track: assigned to it, or held for it
    // in an ambiguity (a crossing's merged point): the target is still there
    // though its position is not updated. Reporting while coasting counts
    // from here.
    TimeNs support_time = 0;
    TimeNs point_time = 0;  // last point assigned (update_time also counts bearings)
    TimeNs birth_time = 0;
    std::uint64_t hit_history = 0;  // bit k: a point k frames ago
    double score = 0.0;             // log-likelihood ratio, target vs false points
    int num_updates = 0;
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // first position
    Eigen::Matrix3d anchor_covariance = Eigen::Matrix3d::Identity();
    bool has_moved = false;
    // Posterior before a point that re-acquired the track after it was lost
    // (no point for more than report_coast_s), kept until three updates in a
    // row confirm that point: if it was a false point that pulled the track
    // off, a new track of the same UAV can still be handed back.
    KinematicState before_reacquisition;
    TimeNs before_reacquisition_time = 0;
    bool reacquiring = false;
    // Scatter of the points about their weighted mean (relative to the
    // anchor) while the track has not moved: sum of R^-1, of R^-1 d and of
    // d^T R^-1 d, number of points, start of the accumulation.
    Eigen::Matrix3d scatter_information = Eigen::Matrix3d::Zero();
    Eigen::Vector3d scatter_weighted_sum = Eigen::Vector3d::Zero();
    double scatter_quadratic = 0.0;
    int scatter_count = 0;
    TimeNs scatter_start = 0;
    // This frame:
    KinematicState current;  // predicted, then updated if a point came
    int assigned_point = -1;
    bool held = false;            // held on its prediction by an ambiguity this frame
    bool bearing_update = false;  // updated by single-view bearings this frame
    // The candidates of those bearings.
    std::vector<ViewRef> bearing_views;
    // The camera ray of the last support when it was a bearing (zero after
    // a point or a hold): reporting stops once the position sigma along it
    // exceeds bearing_max_along_ray_sigma_m.
    Eigen::Vector3d bearing_ray = Eigen::Vector3d::Zero();
    double deterministic_position_var = 0.0;  // trace of F P F^T, position block
    // Ids of the confirmed tracks merged with this one this frame: one
    // shared blob or one held point.
    std::vector<TrackId> merged_with;
  };
  // Working sets of two steps, defined in their files.
  struct GatedPair;       // tracker_association.cc
  struct CameraBearings;  // tracker_bearings.cc

  // One frame, the steps of Update in order (tracker.cc unless named):
  // 1. the frame's time and counts;
  void BeginFrame(FrameIndex frame, TimeNs time, const std::vector<LocalizedPoint>& points);
  // 2. point covariances: symmetrised, floored by min_point_sigma_m, checked
  //    positive definite (a point that fails is flagged in `used`: never
  //    assigned, never seeds a track);
  std::vector<Eigen::Matrix3d> PointCovariances(const std::vector<LocalizedPoint>& points,
                                                std::vector<char>* used);
  // 3. every track predicted to the frame time, its per-frame flags cleared;
  void PredictTracks();
  // 4. association, established tracks first (tracker_association.cc);
  // 5. Kalman updates with the assigned points and the motion constraints
  //    (a tentative track faster than its class is flagged in `drop`);
  void UpdateWithPoints(const std::vector<LocalizedPoint>& points,
                        const std::vector<Eigen::Matrix3d>& R, const std::vector<char>& ambiguous,
                        std::vector<char>* drop);
  // 6. single-view updates (tracker_bearings.cc);
  // 7. new tentative tracks, 8. the life cycle (tracker_life_cycle.cc);
  // 9. the dropped tracks removed, the confirmed ones reported.
  void RemoveDropped(const std::vector<char>& drop);
  std::vector<TrackState> ReportedTracks() const;

  // Association (tracker_association.cc).
  // Global assignment of the unused valid points to the tracks listed.
  void Associate(const std::vector<int>& track_indices, const std::vector<LocalizedPoint>& points,
                 const std::vector<Eigen::Matrix3d>& point_covariances, bool resolve_ambiguity,
                 std::vector<char>* point_used);
  // The (track, point) pairs inside the chi-square gate and the kinematic
  // bounds, with their cost d^2 + ln det S.
  std::vector<GatedPair> GatePairs(const std::vector<int>& track_indices,
                                   const std::vector<LocalizedPoint>& points,
                                   const std::vector<Eigen::Matrix3d>& point_covariances,
                                   const std::vector<char>& point_used);
  // One cluster of two or more linked pairs (`members`: indices into
  // `pairs`): its assignment, with the ambiguity holds when asked for.
  void AssignCluster(const std::vector<GatedPair>& pairs, const std::vector<int>& members,
                     const std::vector<int>& track_indices, const std::vector<int>& tracks_gating,
                     bool resolve_ambiguity, std::vector<char>* point_used);
  bool Ambiguous(const Eigen::MatrixXd& cost, const AssignmentResult& best, int row) const;
  bool KinematicallyReachable(const Track& track, const Eigen::Vector3d& z,
                              const Eigen::Matrix3d& R) const;
  // Per track: true for a tentative track whose point this frame was not
  // the only one in its gate or is in another tentative track's gate.
  std::vector<char> AmbiguousTentativeHits(const std::vector<int>& tentative,
                                           const std::vector<LocalizedPoint>& points,
                                           const std::vector<Eigen::Matrix3d>& R) const;

  // Point updates (tracker.cc).
  // A frame without a point for `track` (a hold still supports it).
  void MissPoint(Track* track) const;
  // Updates `track` with its point; false if that makes a tentative track a
  // false target (faster than its class can fly).
  bool UpdateWithPoint(Track* track, const LocalizedPoint& point, const Eigen::Matrix3d& R,
                       bool ambiguous_hit);
  // An established track keeps its identity: its velocity is held to the
  // class's physical limit.
  void HoldSpeedLimit(Track* track) const;

  // Single-view updates of the confirmed tracks without a point this frame,
  // one camera after the other (`points`: this frame's, for the cameras
  // each assigned point was seen in). tracker_bearings.cc.
  void UpdateWithBearings(const std::vector<BearingObservation>& bearings,
                          const std::vector<LocalizedPoint>& points);
  std::vector<int> BearingEligibleTracks() const;
  // This camera's usable bearings; false if it has none.
  bool CollectCameraBearings(int camera, const std::vector<BearingObservation>& bearings,
                             CameraBearings* cb) const;
  void ListBearingTracks(const std::vector<int>& eligible,
                         const std::vector<LocalizedPoint>& points, CameraBearings* cb) const;
  // Predicted bearings and gate radii of every listed track, and the gated
  // (eligible track, bearing) costs; false if no pair is gated.
  bool GateBearings(const std::vector<BearingObservation>& bearings, CameraBearings* cb);
  // No bearing for the tracks of a cluster with fewer candidates than tracks.
  void RefuseBearingsOfMergedClusters(CameraBearings* cb);
  void ApplyBearings(const std::vector<BearingObservation>& bearings,
                     const std::vector<int>& eligible, const CameraBearings& cb);
  // Merged blobs shared by the tracks whose UAVs one candidate holds
  // (share_merged_blobs), after every camera's ApplyBearings; own_bearing:
  // the tracks that took a bearing of their own in some camera this frame
  // (their group takes no blob).
  void ShareMergedBlobs(const std::vector<BearingObservation>& bearings, const CameraBearings& cb,
                        const std::vector<char>& own_bearing);
  // The update of the group's tracks without a point (`takers`, indices
  // into tracks_) by the blob, as one (UpdateGroup); `centre`: the group's
  // mean predicted bearing. False if none took it.
  bool ApplySharedBearing(const std::vector<int>& takers, const BearingObservation& blob,
                          const Eigen::Vector3d& centre, const Eigen::Matrix3d& spread);
  // Records that the tracks of `group` (indices into tracks_) are merged.
  void MarkMerged(const std::vector<int>& group);

  // Life cycle (tracker_life_cycle.cc).
  // Tentative tracks from the points nobody took, unless in an established
  // track's gate.
  void StartTentativeTracks(const std::vector<LocalizedPoint>& points,
                            const std::vector<Eigen::Matrix3d>& R, const std::vector<char>& used,
                            const std::vector<int>& established, std::vector<char>* drop);
  // Confirmation, static ghosts, deletion (flags in `drop`).
  void AdvanceLifeCycle(std::vector<char>* drop);
  // Static-ghost test for a track that has not moved yet, with its point z.
  bool Moved(Track* track, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) const;
  // Hands a tentative track about to be confirmed to the closest coasting
  // confirmed track that could have flown to it or whose gate holds it
  // (which keeps its id); true if one took it. (Tracks flagged in `dropped`
  // are not candidates.)
  bool ContinueCoastingTrack(const Track& tentative, const std::vector<char>& dropped);
  // Score increment of a point with `views` views and this innovation.
  double HitScore(const Innovation& innovation, const LocalizedPoint& point) const;
  // -ln(false_point_view_factor) per view beyond two: what the extra views
  // of a point say against a false point (part of HitScore, and the score
  // a new track starts with).
  double ExtraViewScore(int views) const;

  TrackState Report(const Track& track) const;
  double NoisePsd(int class_index) const;

  TrackerOptions options_;
  TrackerStats stats_;
  std::vector<Track> tracks_;
  TrackId next_id_ = 1;
  FrameIndex frame_ = 0;
  TimeNs time_ = 0;
  bool started_ = false;
};

}  // namespace skywatch
