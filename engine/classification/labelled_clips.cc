#include "engine/classification/labelled_clips.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <optional>

#include "engine/core/csv_reader.h"
#include "engine/core/error.h"

namespace skywatch {

int ModelClassOfLabel(const std::string& name, const std::string& where) {
  if (name == "DRONE") return kModelDrone;
  if (name == "BIRD") return kModelBird;
  if (name == "AIRPLANE" || name == "HELICOPTER") return kModelAircraft;
  throw InputError(where + ": unknown class '" + name + "' (DRONE, BIRD, AIRPLANE, HELICOPTER)");
}

std::map<long, std::vector<LabelledBox>> ReadBoxLabels(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw InputError(csv_path + ": cannot read labels");
  CsvReader csv(in, csv_path);
  csv.ReadHeader({"frame", "class", "x_cv", "y_cv", "w", "h"});
  std::map<long, std::vector<LabelledBox>> out;
  while (csv.Next()) {
    LabelledBox b;
    b.x = csv.Finite("x_cv");
    b.y = csv.Finite("y_cv");
    b.w = csv.Finite("w");
    b.h = csv.Finite("h");
    b.label = ModelClassOfLabel(csv.Text("class"), Where(csv_path, csv.line()));
    out[static_cast<long>(csv.Integer("frame", 0))].push_back(b);
  }
  return out;
}

int MatchBox(const Candidate& c, const std::vector<LabelledBox>& boxes) {
  // Our pixel centres are integers; the label convention's are i + 0.5.
  const double cx = c.x + 0.5, cy = c.y + 0.5;
  int best = -1;
  double best_d = 0;
  for (int b = 0; b < static_cast<int>(boxes.size()); ++b) {
    const LabelledBox& box = boxes[b];
    if (cx >= box.x - box.w / 4 && cx <= box.x + box.w * 1.25 && cy >= box.y - box.h / 4 &&
        cy <= box.y + box.h * 1.25) {
      const double d = std::hypot(cx - (box.x + box.w / 2), cy - (box.y + box.h / 2));
      if (best < 0 || d < best_d) {
        best = b;
        best_d = d;
      }
    }
  }
  return best;
}

namespace {

cv::VideoCapture OpenVideo(const std::string& video) {
  {
    std::ifstream probe(video, std::ios::binary);
    if (!probe) throw InputError(video + ": cannot read video");
  }
  cv::VideoCapture capture;
  try {
    capture.open(video, cv::CAP_FFMPEG);
  } catch (const cv::Exception&) {
    capture.release();
  }
  if (!capture.isOpened()) throw InputError(video + ": not a readable video");
  return capture;
}

bool ReadFrame(cv::VideoCapture& capture, cv::Mat* frame) {
  try {
    return capture.read(*frame) && !frame->empty();
  } catch (const cv::Exception&) {
    return false;
  }
}

CandidateRow MakeRow(long frame, const Candidate& c, const ClipRecord& clip) {
  CandidateRow row;
  row.frame = frame;
  row.candidate = c;
  const auto boxes = clip.boxes.find(frame);
  if (boxes != clip.boxes.end()) row.box = MatchBox(c, boxes->second);
  row.label = row.box >= 0 ? boxes->second[row.box].label : kModelClutter;
  return row;
}

}  // namespace

std::vector<Classification> ClassifyClip(const std::string& name, const std::string& video,
                                         const std::string& labels_csv,
                                         const ClassifierModel& model,
                                         const DetectorOptions& detector_options,
                                         const ClassifierOptions& options, ClipRecord* clip,
                                         Modality* modality) {
  *clip = ClipRecord();
  clip->name = name;
  clip->boxes = ReadBoxLabels(labels_csv);
  cv::VideoCapture capture = OpenVideo(video);
  // The detector is the model's for the camera's modality (known from the
  // first frame with kAuto), as CameraDetectStage builds it.
  std::optional<Detector> detector;
  CameraClassifier classifier(model, options);
  std::vector<Classification> calls;
  cv::Mat frame;
  for (long index = 0; ReadFrame(capture, &frame); ++index) {
    if (!detector)
      detector.emplace(
          ModelDetectorOptions(model, ResolveModality(options.modality, frame), detector_options));
    const std::vector<Candidate> candidates = detector->Process(frame);
    const std::vector<Classification> c = classifier.Process(frame, candidates);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      clip->rows.push_back(MakeRow(index, candidates[i], *clip));
      calls.push_back(c[i]);
    }
    clip->frames = index + 1;
  }
  if (clip->frames == 0) throw InputError(video + ": no decodable frame");
  clip->modality = classifier.modality();
  if (modality) *modality = classifier.modality();
  return calls;
}

ClipRecorder::ClipRecorder(ClipRecord* clip, const DetectorOptions& detector,
                           const FeatureOptions& features)
    : clip_(clip), detector_(detector), tracker_(features) {}

void ClipRecorder::Process(const cv::Mat& frame) {
  const long index = clip_->frames;
  const std::vector<Candidate> candidates = detector_.Process(frame);
  tracker_.Process(frame, candidates, &has_, &x_);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    CandidateRow row = MakeRow(index, candidates[i], *clip_);
    row.has_features = has_[i] != 0;
    if (row.has_features) row.x = x_[i];
    clip_->rows.push_back(row);
  }
  clip_->frames = index + 1;
}

ClipRecord RecordClip(const std::string& name, const std::string& video,
                      const std::string& labels_csv, Modality modality,
                      const DetectorOptions& detector_options,
                      const FeatureOptions& feature_options, double scale) {
  ClipRecord clip;
  clip.name = name;
  clip.modality = modality;
  clip.boxes = ReadBoxLabels(labels_csv);
  if (scale != 1.0) {
    // Pixel i spans [i, i + 1): box edges scale with the image.
    for (auto& [frame, boxes] : clip.boxes) {
      for (LabelledBox& b : boxes) {
        b.x *= scale;
        b.y *= scale;
        b.w *= scale;
        b.h *= scale;
      }
    }
  }
  cv::VideoCapture capture = OpenVideo(video);
  ClipRecorder recorder(&clip, detector_options, feature_options);
  cv::Mat frame, resized;
  while (ReadFrame(capture, &frame)) {
    if (scale == 1.0) {
      recorder.Process(frame);
      continue;
    }
    cv::resize(frame, resized, cv::Size(), scale, scale, cv::INTER_AREA);
    recorder.Process(resized);
  }
  if (clip.frames == 0) throw InputError(video + ": no decodable frame");
  return clip;
}

RowLogProbabilities ScoreRows(const ClipRecord& clip, const LogisticModel& model) {
  RowLogProbabilities out(clip.rows.size());
  for (std::size_t i = 0; i < clip.rows.size(); ++i) {
    if (clip.rows[i].has_features) out[i] = model.LogProbabilities(clip.rows[i].x);
  }
  return out;
}

std::vector<Classification> ReplayClassifications(const ClipRecord& clip,
                                                  const RowLogProbabilities& log_p,
                                                  double temperature,
                                                  const ClassifierOptions& options) {
  std::map<int, TrackletEvidence> evidence;
  std::vector<Classification> out(clip.rows.size());
  for (std::size_t i = 0; i < clip.rows.size(); ++i) {
    const CandidateRow& row = clip.rows[i];
    if (row.candidate.tracklet < 0) {
      out[i] = Decide(TrackletEvidence{}.Probabilities(1.0), 0, options);
      continue;
    }
    TrackletEvidence& e = evidence[row.candidate.tracklet];
    if (row.has_features) e.Add(log_p[i]);
    out[i] = Decide(e.Probabilities(temperature), e.frames, options);
    out[i].tracklet = row.candidate.tracklet;
  }
  return out;
}

void ClipScore::Add(const ClipScore& o) {
  for (int t = 0; t < 3; ++t) {
    for (int c = 0; c < 5; ++c) confusion[t][c] += o.confusion[t][c];
    boxes[t] += o.boxes[t];
    called_drone[t] += o.called_drone[t];
    drone_calls_on[t] += o.drone_calls_on[t];
  }
  scored_frames += o.scored_frames;
  clutter_candidates += o.clutter_candidates;
  for (int c = 0; c < 4; ++c) clutter_calls[c] += o.clutter_calls[c];
}

double ClipScore::DronePrecision() const {
  const long all = drone_calls_on[0] + drone_calls_on[1] + drone_calls_on[2] +
                   clutter_calls[static_cast<int>(TargetClass::kDrone)];
  return all ? static_cast<double>(drone_calls_on[0]) / all : 0.0;
}

ClipScore ScoreClip(const ClipRecord& clip, const std::vector<Classification>& calls,
                    long first_frame) {
  ClipScore s;
  // Rows by frame.
  std::map<long, std::vector<std::size_t>> rows_of_frame;
  for (std::size_t i = 0; i < clip.rows.size(); ++i) rows_of_frame[clip.rows[i].frame].push_back(i);
  for (long f = first_frame; f < clip.frames; ++f) {
    ++s.scored_frames;
    const auto rows = rows_of_frame.find(f);
    const auto boxes = clip.boxes.find(f);
    const int nb = boxes == clip.boxes.end() ? 0 : static_cast<int>(boxes->second.size());
    std::vector<int> nearest(nb, -1);
    std::vector<double> nearest_d(nb, 0);
    std::vector<bool> any_drone(nb, false);
    if (rows != rows_of_frame.end()) {
      for (std::size_t i : rows->second) {
        const CandidateRow& row = clip.rows[i];
        const TargetClass call = calls[i].target_class;
        if (row.box < 0) {
          ++s.clutter_candidates;
          ++s.clutter_calls[static_cast<int>(call)];
          continue;
        }
        const LabelledBox& b = boxes->second[row.box];
        const double d = std::hypot(row.candidate.x + 0.5 - (b.x + b.w / 2),
                                    row.candidate.y + 0.5 - (b.y + b.h / 2));
        if (nearest[row.box] < 0 || d < nearest_d[row.box]) {
          nearest[row.box] = static_cast<int>(i);
          nearest_d[row.box] = d;
        }
        if (call == TargetClass::kDrone) {
          any_drone[row.box] = true;
          ++s.drone_calls_on[b.label];
        }
      }
    }
    for (int b = 0; b < nb; ++b) {
      const int t = boxes->second[b].label;
      ++s.boxes[t];
      if (any_drone[b]) ++s.called_drone[t];
      const int call = nearest[b] < 0 ? 4 : static_cast<int>(calls[nearest[b]].target_class);
      ++s.confusion[t][call];
    }
  }
  return s;
}

}  // namespace skywatch
