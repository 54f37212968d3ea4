#pragma once
// The surveillance pipeline: the real stages plugged into Pipeline<D, R>
// (docs/pipeline.md, "The surveillance pipeline"):
//
//   frames --sync--> detect[c] (CameraDetectStage: Detector + classifier per
//                    camera, its own thread)
//          --> fuse: MakeFrameCandidates -> FrameFusion (Localizer -> Tracker)
//          --> sink: the caller's function gets a SurveillanceResult
//              (per-camera detections, 3D points, the TrackUpdate event)
//
// Used by `skywatch track --video`, `skywatch bench`, the demo site and the
// site engine of `skywatch serve`. Detection can be replaced per camera (the demo's
// observation mode plugs the simulator's candidates in here), everything
// after it is always the production code.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"
#include "engine/detection/detector.h"
#include "engine/events/events.h"
#include "engine/localization/localized_point.h"
#include "engine/localization/localizer.h"
#include "engine/pipeline/camera_detect_stage.h"
#include "engine/pipeline/pipeline.h"
#include "engine/tracking/frame_fusion.h"
#include "engine/tracking/tracker.h"

namespace skywatch {

// One camera's candidates in one frame set, as observation rows (frame, t,
// camera id, x, y, w, h, score).
using CameraDetections = std::vector<Observation2d>;

// The detection stage of one camera (called from that camera's worker only).
using DetectFunction = std::function<std::vector<Candidate>(const Frame&)>;
// Makes camera c's detection stage; called once per camera at construction.
using DetectorFactory = std::function<DetectFunction(int camera)>;
// A detection stage whose rows come ready-made, with their class fields (the
// candidates an edge node detected and classified, server/scaleout): camera
// c's rows of the frame (frame and t are filled in by fusion).
using ObservationFunction = std::function<CameraDetections(const Frame&)>;
using ObservationFactory = std::function<ObservationFunction(int camera)>;

// Called on camera c's worker with each frame before its detect stage (a
// frame-size check, a display image); may throw to reject the frame.
using FrameHook = std::function<void(int camera, const Frame&)>;
// Called on the fusion thread with each frame set (which camera-frames it
// holds, their ids and times) after its detect stages, before association.
using FrameSetHook = std::function<void(const FrameSet&)>;

struct SurveillanceOptions {
  PipelineOptions pipeline = PipelineOptions::Offline();
  DetectorOptions detector;
  std::vector<cv::Mat> masks;  // per camera in rig order (empty Mat or none: no mask)
  // The per-camera classifier's model (CameraDetectStage); null: the rows
  // carry no class.
  std::shared_ptr<const ClassifierModel> classifier;
  ClassifierOptions classifier_options;
  // The cameras' modalities given explicitly, by camera id (an option, a
  // site config's detector.modality); every other camera runs with the
  // rig's (RigCamera::modality; kAuto when the rig says none: guessed from
  // its first frame). CameraModalities (engine/camera/rig.h) applies the
  // precedence; the modality picks the model's weight group and its
  // detector settings. classifier_options.modality is not used.
  ModalityChoices modalities;
  // CameraDetectStageOptions::background_start for every camera: live
  // cameras (PipelineOptions::Live), so the model's initialisation on the
  // first frame does not stall the set stream.
  bool background_start = false;
  FrameHook before_detect;   // optional
  FrameSetHook before_fuse;  // optional
  LocalizerOptions localizer;
  TrackerOptions tracker;
  TrackClassOptions track_class{};  // the tracks' class fusion (track_class.h)
  // Empty: the per-camera detect stage (engine/pipeline/camera_detect_stage.h:
  // Detector(detector) with masks[c], then the classifier when set). Set:
  // these candidates instead (the demo's simulated cameras), no class.
  DetectorFactory detectors;
  // Set (and `detectors` empty): these rows instead, classes kept.
  ObservationFactory observations;
};

// What one frame set yields, handed to the sink.
struct SurveillanceResult {
  FrameIndex frame = 0;
  TimeNs time = 0;
  CameraMask cameras = 0;                 // cameras present in the set
  std::vector<Observation2d> detections;  // every camera's candidates, rig order
  std::vector<LocalizedPoint> points;     // after association + triangulation
  std::vector<TrackState> tracks;         // the tracker's report (confirmed, coasting)
  events::TrackUpdate update;             // the same tracks as the engine's event
};

// The tracker's report as the engine's event (t in rig seconds).
events::TrackUpdate ToTrackUpdate(FrameIndex frame, TimeNs time,
                                  const std::vector<TrackState>& tracks);

// Candidates of camera `camera_id` in frame set (frame, time) as rows.
CameraDetections ToObservations(FrameIndex frame, TimeNs time, const CameraId& camera_id,
                                const std::vector<Candidate>& candidates);

class SurveillancePipeline {
 public:
  using Sink = std::function<void(SurveillanceResult&)>;  // on the sink thread, set order

  // `sources[c]` delivers rig camera c. Throws std::invalid_argument when the
  // rig lacks a pose (or is null), the counts differ or an option is bad.
  // The rig is shared with the fusion stage and its localiser, never
  // changed; the `const Rig&` form makes the shared copy.
  SurveillancePipeline(std::shared_ptr<const Rig> rig,
                       std::vector<std::unique_ptr<FrameSource>> sources,
                       SurveillanceOptions options, Sink sink);
  SurveillancePipeline(const Rig& rig, std::vector<std::unique_ptr<FrameSource>> sources,
                       SurveillanceOptions options, Sink sink);
  ~SurveillancePipeline();
  SurveillancePipeline(const SurveillancePipeline&) = delete;
  SurveillancePipeline& operator=(const SurveillancePipeline&) = delete;

  void SetCameraStateCallback(CameraStateCallback callback);  // before Start()
  void Start();
  void Stop();  // drains: every synchronised set reaches the sink
  void Wait();  // until every source has ended and everything has drained

  // The machinery's snapshot with stage names by camera id ("detect[cam1]")
  // and the fusion stage split into "localize" and "track".
  PipelineStats Stats() const;
  events::HealthUpdate Health(double t) const;
  // The first exception message of a detect or fuse stage ("" if none): the
  // machinery only counts them, offline callers turn this into an error.
  std::string FirstStageError() const;
  // Frame sets whose time was before the previous set's (a camera or host
  // clock that stepped back): at each, the tracks were ended and tracking
  // restarted on the new time line (FrameFusion::Restart), with one log line
  // (at most one every 10 s).
  std::int64_t TimeSteps() const { return time_steps_.load(); }

  const Rig& rig() const { return *rig_; }
  const std::vector<CameraId>& camera_ids() const { return camera_ids_; }

 private:
  SurveillanceResult Fuse(const DetectedSet<CameraDetections>& set);
  void RestartIfTimeWentBack(FrameIndex frame, TimeNs time);
  void NoteError(const std::string& stage, const std::exception& e);

  // One immutable rig, shared with the fusion stage and its localiser.
  std::shared_ptr<const Rig> rig_;
  std::vector<CameraId> camera_ids_;
  FrameFusion fusion_;                   // fusion thread only
  std::optional<TimeNs> last_set_time_;  // fusion thread only
  TimeNs last_step_log_ = 0;             // fusion thread only (steady)
  std::atomic<std::int64_t> time_steps_{0};
  std::vector<DetectFunction> detect_;                      // options.detectors
  std::vector<ObservationFunction> observe_;                // or options.observations
  std::vector<std::unique_ptr<CameraDetectStage>> stages_;  // or the detect stage
  FrameHook before_detect_;
  FrameSetHook before_fuse_;
  TimingRecorder localize_timing_, track_timing_;
  mutable std::mutex error_mutex_;
  std::string first_error_;
  std::unique_ptr<Pipeline<CameraDetections, SurveillanceResult>> pipeline_;
};

}  // namespace skywatch
