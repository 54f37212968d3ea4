#pragma once
// The per-camera detect stage (issue 18, issue 23): Detector, then the
// tracklet classifier on the same frame, giving observation rows with their
// per-camera class (class, class_score, tracklet, probabilities). One
// implementation for `skywatch detect`, `track --video`, the surveillance
// pipeline and the site engine of `serve` (docs/detection.md "Classes").
// It lives here because classification comes after detection in the
// library order and both come before the pipeline.
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/classification/classifier.h"
#include "engine/core/observation.h"
#include "engine/detection/detector.h"
#include "engine/detection/video_detection.h"

namespace skywatch {

struct CameraDetectStageOptions {
  // The detector; with a classifier, the model's settings for the camera's
  // modality are added (ModelDetectorOptions: the adaptive radius where the
  // model was trained on it), once the modality is known (kAuto: from the
  // first frame).
  DetectorOptions detector;
  cv::Mat mask;  // 8-bit, 0 = ignore; empty: none
  // The classifier's model (shared read-only between cameras); null: no
  // classification, the rows carry no class (byte-identical detector rows).
  std::shared_ptr<const ClassifierModel> classifier;
  ClassifierOptions classifier_options;  // .modality: the camera's (kAuto: guessed)
  // Live cameras: the first frame (the background model's initialisation,
  // some 10x a frame's detection) is processed on a thread of its own, and
  // the frames that come meanwhile yield no rows and do not reach the model
  // (counted in frames_skipped_at_start), so the set stream keeps its rate
  // at start-up (issue 24). That thread runs kBackgroundStartNiceIncrement
  // nice steps below the caller, so the set stream keeps the cores it needs.
  // Off (recorded footage): every frame is processed in order, the rows are
  // the same whatever the machine's speed.
  bool background_start = false;
};

// How much lower a background start's thread runs (nice steps).
inline constexpr int kBackgroundStartNiceIncrement = 10;

// LoadClassifier(path), "" = DefaultClassifierModelPath(). InputError naming
// the file when it is missing, unreadable, corrupt or incomplete.
std::shared_ptr<const ClassifierModel> LoadClassifierModel(const std::string& path = "");

// Copies a Classification into the row's class fields.
void SetClass(const Classification& c, Observation2d* row);

// One camera's stage. Not thread-safe: one per camera (its worker thread).
class CameraDetectStage {
 public:
  CameraDetectStage(CameraId camera, const CameraDetectStageOptions& options);
  ~CameraDetectStage();  // waits for a background start
  // One frame (the Detector's formats) -> its candidates as rows of frame
  // `index`, time t, with the class fields when classifying.
  std::vector<Observation2d> Process(const cv::Mat& frame, FrameIndex index, double t);
  // The detector's counters (zero before the first frame).
  const DetectorStats& detector_stats() const;
  // The detector's options (with the model's for the camera's modality);
  // before the first frame of a kAuto camera, the options as given.
  const DetectorOptions& detector_options() const { return detector_options_; }
  bool classifies() const { return classifier_ != nullptr; }
  long frames_skipped_at_start() const { return skipped_at_start_; }
  const CameraId& camera() const { return camera_; }

 private:
  std::vector<Observation2d> ProcessNow(const cv::Mat& frame, FrameIndex index, double t);
  void MakeDetector(const cv::Mat& first_frame);

  CameraId camera_;
  DetectorOptions detector_options_;
  cv::Mat mask_;
  std::optional<Detector> detector_;  // built when the camera's modality is known
  std::unique_ptr<CameraClassifier> classifier_;
  std::shared_ptr<const ClassifierModel> model_;
  ClassifierOptions::ModalityChoice modality_choice_ = ClassifierOptions::ModalityChoice::kAuto;
  bool background_start_ = false;
  bool started_ = false;
  std::future<void> starting_;  // the background start, while it runs
  long skipped_at_start_ = 0;
};

// The stage on every frame of a recorded video (ForEachVideoFrame's rules
// and errors; options.mask must match the frame size). `skywatch detect`.
std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const CameraDetectStageOptions& options,
                                       VideoDetectionStats* stats = nullptr);

}  // namespace skywatch
