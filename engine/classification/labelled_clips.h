#pragma once
// Labelled clips (the Halmstad CSV box format, ../shared/data/real/detection)
// for training and scoring the classifier: run the detector and the tracklet
// features over a clip, match candidates to labelled boxes, and score
// classifications per box and per frame (docs/classification.md).
#include <array>
#include <map>
#include <string>
#include <vector>

#include "engine/classification/classifier.h"
#include "engine/classification/features.h"
#include "engine/detection/detector.h"

namespace skywatch {

struct LabelledBox {
  double x = 0, y = 0, w = 0, h = 0;  // 0-based, pixel i spans [i, i+1) (x_cv, y_cv)
  int label = kModelClutter;          // ModelClass of the box's class
};
// "DRONE" -> drone, "BIRD" -> bird, "AIRPLANE"/"HELICOPTER" -> aircraft;
// InputError for another name.
int ModelClassOfLabel(const std::string& name, const std::string& where);
// frame -> boxes. Columns frame,class,x_cv,y_cv,w,h. InputError naming the file.
std::map<long, std::vector<LabelledBox>> ReadBoxLabels(const std::string& csv_path);

// The index of a box whose grown box (a quarter of its size on each side)
// holds the candidate's centre, the nearest such box by centre; -1 if none.
// The scoring rule of tests/detection/real_footage_test.cc.
int MatchBox(const Candidate& c, const std::vector<LabelledBox>& boxes);

// One candidate of one frame with its tracklet features.
struct CandidateRow {
  long frame = 0;
  Candidate candidate;
  int box = -1;               // index into the frame's boxes, -1 = on no labelled object
  int label = kModelClutter;  // the box's class, clutter when box < 0
  bool has_features = false;
  FeatureVector x{};
};

struct ClipRecord {
  std::string name;
  Modality modality = Modality::kVisible;
  long frames = 0;
  std::map<long, std::vector<LabelledBox>> boxes;
  std::vector<CandidateRow> rows;  // in frame order, candidates in detector order
};

// Runs Detector(detector) and TrackletFeatureTracker(features) on one
// camera's frames, appending the rows of each frame to `clip` (labelled
// from clip->boxes of that frame; the frame index is clip->frames).
class ClipRecorder {
 public:
  ClipRecorder(ClipRecord* clip, const DetectorOptions& detector, const FeatureOptions& features);
  void Process(const cv::Mat& frame);

 private:
  ClipRecord* clip_;
  Detector detector_;
  TrackletFeatureTracker tracker_;
  std::vector<char> has_;
  std::vector<FeatureVector> x_;
};

// Decodes `video`, runs Detector(detector) and TrackletFeatureTracker(features)
// on every frame. InputError naming the file when it cannot be read.
// `scale` != 1 resizes every frame (area interpolation) and the boxes by it
// before detection: the same flight seen from farther (< 1) or nearer.
ClipRecord RecordClip(const std::string& name, const std::string& video,
                      const std::string& labels_csv, Modality modality,
                      const DetectorOptions& detector, const FeatureOptions& features,
                      double scale = 1.0);

// Per-row log-probabilities of some model (rows without features: unused).
using RowLogProbabilities = std::vector<ClassProbabilities>;
RowLogProbabilities ScoreRows(const ClipRecord& clip, const LogisticModel& model);

// Settled classification of every row, replaying the CameraClassifier's
// evidence rule (TrackletEvidence + Decide) in row order.
std::vector<Classification> ReplayClassifications(const ClipRecord& clip,
                                                  const RowLogProbabilities& log_p,
                                                  double temperature,
                                                  const ClassifierOptions& options);

// Scoring from `first_frame` on. Boxes are called by their nearest matched
// candidate (for the confusion matrix); "called drone" for the issue's
// acceptance is any matched candidate called drone.
struct ClipScore {
  // confusion[true][call]: true = drone, bird, aircraft boxes (ModelClass 0-2);
  // call = drone, bird, aircraft, unknown (TargetClass) or 4 = not detected.
  std::array<std::array<long, 5>, 3> confusion{};
  std::array<long, 3> boxes{};           // labelled boxes per true class
  std::array<long, 3> called_drone{};    // boxes with any matched candidate called drone
  std::array<long, 3> drone_calls_on{};  // candidates called drone on a box of each class
  long scored_frames = 0;
  long clutter_candidates = 0;          // candidates on no labelled object
  std::array<long, 4> clutter_calls{};  // their calls (TargetClass)
  void Add(const ClipScore& o);
  // Drone candidates on drone boxes over all candidates called drone.
  double DronePrecision() const;
};
ClipScore ScoreClip(const ClipRecord& clip, const std::vector<Classification>& calls,
                    long first_frame);

// The online path on one clip: Detector(ModelDetectorOptions(model, the
// camera's modality, detector)) + CameraClassifier(model, options) on every
// frame, as the live pipeline runs them; fills `clip`
// (rows without features) and returns the calls, one per row.
std::vector<Classification> ClassifyClip(const std::string& name, const std::string& video,
                                         const std::string& labels_csv,
                                         const ClassifierModel& model,
                                         const DetectorOptions& detector,
                                         const ClassifierOptions& options, ClipRecord* clip,
                                         Modality* modality = nullptr);

}  // namespace skywatch
