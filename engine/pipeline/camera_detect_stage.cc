#include "engine/pipeline/camera_detect_stage.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <utility>

namespace skywatch {
namespace {

// Lowers the calling thread's CPU priority by `increment` nice steps (on
// Linux the nice value is a thread's own, setpriority(2)). Best effort: on
// failure the thread keeps its priority.
void LowerThisThreadPriority(int increment) {
  const auto tid = static_cast<id_t>(gettid());
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return;
  setpriority(PRIO_PROCESS, tid, std::min(19, current + increment));
}

}  // namespace

std::shared_ptr<const ClassifierModel> LoadClassifierModel(const std::string& path) {
  return std::make_shared<const ClassifierModel>(
      LoadClassifier(path.empty() ? std::string(DefaultClassifierModelPath()) : path));
}

// The model's class indices are TargetClass's, clutter in unknown's place.
static_assert(kNumModelClasses == kNumTargetClasses);
static_assert(kModelDrone == static_cast<int>(TargetClass::kDrone) &&
              kModelBird == static_cast<int>(TargetClass::kBird) &&
              kModelAircraft == static_cast<int>(TargetClass::kAircraft) &&
              kModelClutter == static_cast<int>(TargetClass::kUnknown));

void SetClass(const Classification& c, Observation2d* row) {
  row->target_class = c.target_class;
  row->class_score = c.score;
  row->tracklet = c.tracklet;
  for (int k = 0; k < kNumTargetClasses; ++k)
    row->class_probabilities[static_cast<std::size_t>(k)] = c.probabilities[k];
}

CameraDetectStage::CameraDetectStage(CameraId camera, const CameraDetectStageOptions& options)
    : camera_(std::move(camera)),
      detector_options_(options.detector),
      mask_(options.mask),
      model_(options.classifier),
      modality_choice_(options.classifier_options.modality),
      background_start_(options.background_start) {
  if (options.classifier)
    classifier_ =
        std::make_unique<CameraClassifier>(*options.classifier, options.classifier_options);
  // Without a classifier, or with the camera's modality given, the detector
  // is known now; a kAuto camera's waits for its first frame.
  if (!model_ || modality_choice_ != ClassifierOptions::ModalityChoice::kAuto) MakeDetector({});
}

void CameraDetectStage::MakeDetector(const cv::Mat& first_frame) {
  if (model_)
    detector_options_ = ModelDetectorOptions(
        *model_, ResolveModality(modality_choice_, first_frame), detector_options_);
  detector_.emplace(detector_options_);
  if (!mask_.empty()) detector_->SetMask(mask_);
}

const DetectorStats& CameraDetectStage::detector_stats() const {
  static const DetectorStats kNone{};
  return detector_ ? detector_->stats() : kNone;
}

CameraDetectStage::~CameraDetectStage() {
  if (starting_.valid()) starting_.wait();
}

std::vector<Observation2d> CameraDetectStage::Process(const cv::Mat& frame, FrameIndex index,
                                                      double t) {
  if (starting_.valid()) {
    if (starting_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      ++skipped_at_start_;
      return {};
    }
    starting_.get();  // rethrows the start's error
  } else if (background_start_ && !started_) {
    started_ = true;
    // The frame's pixels are shared, not copied; the first frame yields no
    // rows (Detector::Process initialises the model on it).
    starting_ = std::async(std::launch::async, [this, frame, index, t] {
      // Below the stream's threads: with many cameras starting at once their
      // initialisations would otherwise hold the cores while the first sets
      // (empty, but still to be synchronised, fused and sunk) wait.
      LowerThisThreadPriority(kBackgroundStartNiceIncrement);
      ProcessNow(frame, index, t);
    });
    return {};
  }
  started_ = true;
  return ProcessNow(frame, index, t);
}

std::vector<Observation2d> CameraDetectStage::ProcessNow(const cv::Mat& frame, FrameIndex index,
                                                         double t) {
  if (!detector_) MakeDetector(frame);
  const std::vector<Candidate> candidates = detector_->Process(frame);
  std::vector<Observation2d> rows;
  rows.reserve(candidates.size());
  for (const Candidate& c : candidates) rows.push_back(ToObservation(c, index, t, camera_));
  if (classifier_) {
    // Every frame, with or without candidates: the classifier counts frames
    // to forget tracklets.
    const std::vector<Classification> classes = classifier_->Process(frame, candidates);
    for (std::size_t i = 0; i < rows.size(); ++i) SetClass(classes[i], &rows[i]);
  }
  return rows;
}

std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const CameraDetectStageOptions& options,
                                       VideoDetectionStats* stats) {
  CameraDetectStage stage(camera, options);
  std::vector<Observation2d> rows;
  VideoDetectionStats local;
  ForEachVideoFrame(
      video_path, options.mask,
      [&](const cv::Mat& frame, FrameIndex index, double t) {
        for (Observation2d& row : stage.Process(frame, index, t)) rows.push_back(std::move(row));
      },
      &local);
  local.detector = stage.detector_stats();
  if (stats) *stats = local;
  return rows;
}

}  // namespace skywatch
