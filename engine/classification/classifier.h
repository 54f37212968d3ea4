#pragma once
// Target classes of per-camera tracklets (docs/classification.md): a
// multinomial logistic regression on the tracklet features of
// engine/classification/features.h, one weight group per modality (visible,
// thermal, mono-visible: own standardisation, biases and temperature, shared
// feature weights), evidence accumulated over the tracklet's life as the mean of the
// per-frame log-probabilities, calibrated by one temperature fitted on
// cross-validated (by clip) outputs. Deterministic: no random numbers.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "engine/classification/features.h"
#include "engine/core/modality.h"
#include "engine/core/target_class.h"
#include "engine/detection/detector.h"

namespace skywatch {

// The spec's classes ("Target classes"): TargetClass and TargetClassName
// live in engine/core/target_class.h (rows and tracks of every module carry
// them).

// The model's classes: the three named ones and clutter (detector candidates
// on no labelled object). Clutter is reported as `unknown`.
enum ModelClass : int {
  kModelDrone = 0,
  kModelBird,
  kModelAircraft,
  kModelClutter,
  kNumModelClasses
};
using ClassProbabilities = std::array<double, kNumModelClasses>;

// The camera modalities (visible, thermal, mono-visible) that pick the
// model's weight group: engine/core/modality.h.

struct LogisticModel {
  FeatureVector mean{};   // feature standardisation
  FeatureVector scale{};  // (x - mean) / scale
  // weights[k][0] is class k's bias, weights[k][1 + j] feature j's weight.
  std::array<std::array<double, kNumFeatures + 1>, kNumModelClasses> weights{};
  double temperature = 1.0;  // settled p ~ exp(mean log p / temperature)
  bool trained = false;
  // (x - mean) / scale, clamped to +-6 (outliers do not dominate).
  double Standardise(double x, int j) const {
    const double z = (x - mean[j]) / scale[j];
    return z < -6 ? -6 : (z > 6 ? 6 : z);
  }
  // Per-frame log-probabilities (log softmax) of one feature vector.
  ClassProbabilities LogProbabilities(const FeatureVector& x) const;
};

// The detector settings a modality's training candidates came from; the
// run time detects that modality's cameras with them (ModelDetectorOptions),
// so the model sees the candidates it was trained on.
struct ModalityDetector {
  bool adaptive_radius = false;  // VibeOptions::adaptive_radius
  bool point_targets = false;    // DetectorOptions::point_targets.enabled (optional in the file)
};

struct ClassifierModel {
  FeatureOptions features;
  std::array<LogisticModel, kNumModalities> modality;       // indexed by Modality
  std::array<ModalityDetector, kNumModalities> detector{};  // indexed by Modality
  std::string description;                                  // provenance (training command, data)
};

// `base` with the model's detector settings for `modality` (the adaptive
// radius and the point targets on where the model was trained with them;
// `base`'s own on stays on).
DetectorOptions ModelDetectorOptions(const ClassifierModel& model, Modality modality,
                                     DetectorOptions base);

// The committed model of this source tree
// (engine/classification/models/halmstad.yml, absolute path fixed at build
// time); a deployment passes its own path to LoadClassifier.
const char* DefaultClassifierModelPath();

// Reads a model written by SaveClassifier (OpenCV FileStorage YAML/JSON).
// Throws InputError naming `path` when it is missing, unreadable, corrupt or
// incomplete.
ClassifierModel LoadClassifier(const std::string& path);
// Writes atomically; deterministic text for the same model.
void SaveClassifier(const ClassifierModel& model, const std::string& path);

// One training sample: a tracklet's window features at one frame.
struct TrainingSample {
  FeatureVector x{};
  int label = kModelClutter;  // ModelClass
  double weight = 1.0;
  int group = 0;  // TrainLogisticGroups: e.g. the modality
};
struct TrainOptions {
  double l2 = 1e-3;       // ridge on the weights (not the biases), per unit total weight
  int iterations = 1000;  // full-batch gradient steps (Nesterov momentum)
  double step = 1.0;      // times 1 / (the loss's curvature bound)
  void Check() const;
};
// Fits standardisation and weights; deterministic for the same samples in
// the same order. temperature is left at 1.
LogisticModel TrainLogistic(const std::vector<TrainingSample>& samples,
                            const TrainOptions& options);
// One model per group (TrainingSample::group in [0, num_groups)): each group
// has its own standardisation and biases, the feature weights are shared
// (pooled over the groups). Throws std::invalid_argument for a group without
// samples.
std::vector<LogisticModel> TrainLogisticGroups(const std::vector<TrainingSample>& samples,
                                               int num_groups, const TrainOptions& options);

// Evidence of one tracklet: the running sum of per-frame log-probabilities.
struct TrackletEvidence {
  ClassProbabilities sum_log{};
  int frames = 0;  // frames with features
  void Add(const ClassProbabilities& log_p) {
    for (int k = 0; k < kNumModelClasses; ++k) sum_log[k] += log_p[k];
    ++frames;
  }
  // Settled probabilities: softmax(mean log p / temperature); uniform with
  // no evidence.
  ClassProbabilities Probabilities(double temperature) const;
};

struct ClassifierOptions {
  // Frames with features a tracklet needs before it gets a named class.
  int min_evidence_frames = 10;
  // The named class is reported only with at least this settled probability.
  double min_class_probability = 0.5;
  // Tracklets not seen for this many frames are forgotten.
  int forget_after_frames = 15;
  // The camera's modality; kAuto (the fallback when neither an option nor
  // the rig says) guesses from the first frame: real colour is visible, grey
  // is thermal. A mono visible camera must say kMonoVisible.
  using ModalityChoice = skywatch::ModalityChoice;
  ModalityChoice modality = ModalityChoice::kAuto;
  void Check() const;
};
// The modality a camera with `choice` has, given its first frame (kAuto:
// FrameHasColour ? visible : thermal).
Modality ResolveModality(ClassifierOptions::ModalityChoice choice, const cv::Mat& first_frame);

struct Classification {
  TargetClass target_class = TargetClass::kUnknown;
  // Probability of target_class; for unknown, 1 - the largest of the three
  // named classes' probabilities.
  double score = 0;
  int tracklet = -1;  // Candidate::tracklet
  ClassProbabilities probabilities{};
  int evidence_frames = 0;
};

// The class of a settled probability vector under the options' rule.
Classification Decide(const ClassProbabilities& p, int evidence_frames,
                      const ClassifierOptions& options);

// Per camera, beside its Detector: give it every frame and that frame's
// candidates (with their Candidate::tracklet). Not thread-safe; one per camera.
class CameraClassifier {
 public:
  CameraClassifier(const ClassifierModel& model, ClassifierOptions options = {});
  // `frame`: the frame the detector saw (8-bit mono, BGR or BGRA). Returns
  // one Classification per candidate, same order. A modality whose group the
  // model has not trained calls every candidate unknown.
  std::vector<Classification> Process(const cv::Mat& frame,
                                      const std::vector<Candidate>& candidates);
  Modality modality() const { return modality_; }
  int num_tracklets() const { return features_.num_tracklets(); }

 private:
  ClassifierModel model_;
  ClassifierOptions options_;
  Modality modality_ = Modality::kVisible;
  bool modality_set_ = false;
  TrackletFeatureTracker features_;
  struct Evidence {
    TrackletEvidence evidence;
    long last_frame = 0;
  };
  std::map<int, Evidence> evidence_;
  long frame_ = -1;
  std::vector<char> has_features_;
  std::vector<FeatureVector> x_;
};

// True when a BGR frame has real colour (not grey stored as three channels).
bool FrameHasColour(const cv::Mat& frame);

}  // namespace skywatch
