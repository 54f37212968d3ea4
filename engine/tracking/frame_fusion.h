#pragma once
// Fusion of one synchronised frame set, the one place every producer of 3D
// tracks runs it (skywatch track --observations, the surveillance pipeline
// of track --video / serve / bench, the recovery simulation):
//
//   predict the confirmed tracks to the set's time
//   -> Localizer::Localize(candidates, predictions)    (3D points)
//   -> Tracker::Update(points, unused candidates as bearings)
//      (point updates, then single-view bearing updates of the confirmed
//       tracks no point updated; docs/tracking.md)
//   -> TrackClassFusion::Update (each reported track's class, from its
//      candidates' per-camera classes and its 3D evidence)
//
//   FrameFusion fusion(rig, options);
//   for each frame set: FusedFrame out = fusion.Process(candidates);
//
// Like Localizer and Tracker, one FrameFusion serves one stream on one
// thread.
#include <memory>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/localization/localized_point.h"
#include "engine/localization/localizer.h"
#include "engine/tracking/track_class.h"
#include "engine/tracking/tracker.h"

namespace skywatch {

struct FusionOptions {
  LocalizerOptions localizer;
  TrackerOptions tracker;
  // Localize with the confirmed tracks' predictions (track-aided
  // association, docs/tracking.md); false: candidates alone.
  bool track_aided = true;
  // The class of each reported track (track_class.h).
  TrackClassOptions track_class{};
};

struct FusedFrame {
  std::vector<LocalizedPoint> points;  // the localiser's 3D points
  std::vector<TrackState> tracks;      // the tracker's report
  int unused_candidates = 0;           // candidates no point used (offered as bearings)
};

class FrameFusion {
 public:
  // Throws std::invalid_argument like Localizer and Tracker. The rig is
  // shared with the localiser (one immutable copy); the `const Rig&` form
  // makes it.
  FrameFusion(std::shared_ptr<const Rig> rig, const FusionOptions& options);
  FrameFusion(const Rig& rig, const FusionOptions& options);

  // Localize() then Track() (kept apart for callers that time the stages).
  FusedFrame Process(const FrameCandidates& candidates);
  std::vector<LocalizedPoint> Localize(const FrameCandidates& candidates);
  // Tracker update with `points` (from Localize on these candidates) and
  // the candidates none of them used, as bearings, then the tracks' class
  // fusion (TrackState::target_class, class_score). Throws
  // std::invalid_argument when time goes backwards (Tracker::Update).
  std::vector<TrackState> Track(const FrameCandidates& candidates,
                                const std::vector<LocalizedPoint>& points,
                                int* unused_candidates = nullptr);

  // The candidates of `candidates` that no point uses, as world bearings
  // with their covariance (the localiser's per-camera pixel sigma through each
  // camera's model); at most max_candidates_per_camera per camera, as the
  // localiser reads them.
  std::vector<BearingObservation> UnusedBearings(const FrameCandidates& candidates,
                                                 const std::vector<LocalizedPoint>& points) const;

  // Tracker::Restart and the tracks' class evidence forgotten: the next set
  // may be at any time (a live stream whose clock went back).
  void Restart();

  const Localizer& localizer() const { return localizer_; }
  const Tracker& tracker() const { return tracker_; }
  Tracker& tracker() { return tracker_; }  // e.g. SetTrackClass
  const TrackClassFusion& track_class() const { return track_class_; }

 private:
  std::shared_ptr<const Rig> rig_;  // never null; the localiser's
  Localizer localizer_;
  Tracker tracker_;
  TrackClassFusion track_class_;
  bool track_aided_ = true;
};

}  // namespace skywatch
