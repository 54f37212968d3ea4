#pragma once
// The per-camera detect stage (issue 18, issue 23): Detector, then the
// tracklet classifier on the same frame, giving observation rows with their
// per-camera class (class, class_score, tracklet, probabilities). One
// implementation for `skywatch detect`, `track --video`, the surveillance
// pipeline and the site engine of `serve` (docs/detection.md "Classes").
// It lives here because classification comes after detection in the
// library order and both come before the pipeline.
#include <memory>
#include <string>
#include <vector>

#include "engine/classification/classifier.h"
#include "engine/core/observation.h"
#include "engine/detection/detector.h"
#include "engine/detection/video_detection.h"

namespace skywatch {

struct CameraDetectStageOptions {
  DetectorOptions detector;
  cv::Mat mask;  // 8-bit, 0 = ignore; empty: none
  // The classifier's model (shared read-only between cameras); null: no
  // classification, the rows carry no class (byte-identical detector rows).
  std::shared_ptr<const ClassifierModel> classifier;
  ClassifierOptions classifier_options;
};

// LoadClassifier(path), "" = DefaultClassifierModelPath(). InputError naming
// the file when it is missing, unreadable, corrupt or incomplete.
std::shared_ptr<const ClassifierModel> LoadClassifierModel(const std::string& path = "");

// Copies a Classification into the row's class fields.
void SetClass(const Classification& c, Observation2d* row);

// One camera's stage. Not thread-safe: one per camera (its worker thread).
class CameraDetectStage {
 public:
  CameraDetectStage(CameraId camera, const CameraDetectStageOptions& options);
  // One frame (the Detector's formats) -> its candidates as rows of frame
  // `index`, time t, with the class fields when classifying.
  std::vector<Observation2d> Process(const cv::Mat& frame, FrameIndex index, double t);
  const DetectorStats& detector_stats() const { return detector_.stats(); }
  bool classifies() const { return classifier_ != nullptr; }
  const CameraId& camera() const { return camera_; }

 private:
  CameraId camera_;
  Detector detector_;
  std::unique_ptr<CameraClassifier> classifier_;
};

// The stage on every frame of a recorded video (ForEachVideoFrame's rules
// and errors; options.mask must match the frame size). `skywatch detect`.
std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const CameraDetectStageOptions& options,
                                       VideoDetectionStats* stats = nullptr);

}  // namespace skywatch
