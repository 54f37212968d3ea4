#include "engine/classification/classifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <stdexcept>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

// Format 2: three modality groups, each with its detector settings. Format 1
// (visible and thermal only) still loads: its mono-visible group is untrained.
constexpr const char* kFormat = "skywatch-classifier-2";
constexpr const char* kFormat1 = "skywatch-classifier-1";
const std::array<const char*, kNumModelClasses> kModelClassNames = {"drone", "bird", "aircraft",
                                                                    "clutter"};

void Require(bool ok, const char* what, const char* field, const std::string& text) {
  if (!ok) throw std::invalid_argument(std::string(what) + "." + field + ": " + text);
}

ClassProbabilities Softmax(const ClassProbabilities& z) {
  const double m = *std::max_element(z.begin(), z.end());
  ClassProbabilities p{};
  double s = 0;
  for (int k = 0; k < kNumModelClasses; ++k) s += (p[k] = std::exp(z[k] - m));
  for (double& v : p) v /= s;
  return p;
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // YAML needs a float marker for OpenCV to read a real (it reads "1" as int,
  // which is fine, but keep one style).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void WriteSeq(std::ostream& out, const char* key, const double* v, int n, const char* indent) {
  out << indent << key << ": [";
  for (int i = 0; i < n; ++i) out << (i ? ", " : " ") << Number(v[i]);
  out << " ]\n";
}

std::vector<double> ReadSeq(const cv::FileNode& node, const char* key, int n,
                            const std::string& where) {
  const cv::FileNode s = node[key];
  if (s.empty() || !s.isSeq() || static_cast<int>(s.size()) != n) {
    throw InputError(where + ": " + key + " must be a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> v;
  for (const cv::FileNode& e : s) {
    if (!e.isReal() && !e.isInt()) throw InputError(where + ": " + key + " holds a non-number");
    const double x = static_cast<double>(e);
    if (!std::isfinite(x)) throw InputError(where + ": " + key + " holds a non-finite number");
    v.push_back(x);
  }
  return v;
}

double ReadReal(const cv::FileNode& node, const char* key, const std::string& where) {
  const cv::FileNode e = node[key];
  if (e.empty() || (!e.isReal() && !e.isInt())) throw InputError(where + ": " + key + " missing");
  const double x = static_cast<double>(e);
  if (!std::isfinite(x)) throw InputError(where + ": " + key + " is not finite");
  return x;
}

// A 0/1 setting `key` of `node`: `absent` when the key is not there and
// absent >= 0, else InputError (missing, or neither 0 nor 1).
bool ReadFlag(const cv::FileNode& node, const char* key, const std::string& where,
              int absent = -1) {
  if (absent >= 0 && node[key].empty()) return absent != 0;
  const double x = ReadReal(node, key, where);
  if (x != 0 && x != 1) throw InputError(where + ": " + key + " must be 0 or 1");
  return x != 0;
}

}  // namespace

const char* DefaultClassifierModelPath() { return SKYWATCH_DEFAULT_CLASSIFIER_MODEL; }

Modality ResolveModality(ClassifierOptions::ModalityChoice choice, const cv::Mat& first_frame) {
  if (choice != ClassifierOptions::ModalityChoice::kAuto)
    return static_cast<Modality>(static_cast<int>(choice) - 1);
  return FrameHasColour(first_frame) ? Modality::kVisible : Modality::kThermal;
}

DetectorOptions ModelDetectorOptions(const ClassifierModel& model, Modality modality,
                                     DetectorOptions base) {
  const ModalityDetector& d = model.detector[static_cast<int>(modality)];
  if (d.adaptive_radius) base.vibe.adaptive_radius = true;
  if (d.point_targets) base.point_targets.enabled = true;
  return base;
}

ClassProbabilities LogisticModel::LogProbabilities(const FeatureVector& x) const {
  ClassProbabilities z{};
  for (int k = 0; k < kNumModelClasses; ++k) {
    double s = weights[k][0];
    for (int j = 0; j < kNumFeatures; ++j) s += weights[k][1 + j] * Standardise(x[j], j);
    z[k] = s;
  }
  const double m = *std::max_element(z.begin(), z.end());
  double sum = 0;
  for (double v : z) sum += std::exp(v - m);
  const double lse = m + std::log(sum);
  for (double& v : z) v -= lse;
  return z;
}

void TrainOptions::Check() const {
  Require(l2 >= 0, "TrainOptions", "l2", "must be >= 0");
  Require(iterations >= 1, "TrainOptions", "iterations", "must be >= 1");
  Require(step > 0, "TrainOptions", "step", "must be > 0");
}

std::vector<LogisticModel> TrainLogisticGroups(const std::vector<TrainingSample>& samples,
                                               int num_groups, const TrainOptions& options) {
  options.Check();
  if (samples.empty()) throw std::invalid_argument("TrainLogistic: no samples");
  if (num_groups < 1) throw std::invalid_argument("TrainLogistic: num_groups must be >= 1");
  std::vector<LogisticModel> models(num_groups);
  std::vector<double> group_total(num_groups, 0.0);
  double total = 0;
  for (const TrainingSample& s : samples) {
    if (s.group < 0 || s.group >= num_groups)
      throw std::invalid_argument("TrainLogistic: bad group");
    if (s.label < 0 || s.label >= kNumModelClasses)
      throw std::invalid_argument("TrainLogistic: bad label");
    group_total[s.group] += s.weight;
    total += s.weight;
  }
  for (int g = 0; g < num_groups; ++g) {
    if (!(group_total[g] > 0)) throw std::invalid_argument("TrainLogistic: a group without weight");
  }
  // Weighted standardisation per group.
  for (int g = 0; g < num_groups; ++g) {
    LogisticModel& m = models[g];
    for (int j = 0; j < kNumFeatures; ++j) {
      double mu = 0;
      for (const TrainingSample& s : samples) {
        if (s.group == g) mu += s.weight * s.x[j];
      }
      mu /= group_total[g];
      double var = 0;
      for (const TrainingSample& s : samples) {
        if (s.group == g) var += s.weight * (s.x[j] - mu) * (s.x[j] - mu);
      }
      m.mean[j] = mu;
      m.scale[j] = std::max(std::sqrt(var / group_total[g]), 1e-6);
    }
  }
  // Design: one bias per group, then the shared feature weights.
  const int n = static_cast<int>(samples.size());
  const int kd = num_groups + kNumFeatures;
  std::vector<double> z(static_cast<std::size_t>(n) * kd, 0.0);
  for (int i = 0; i < n; ++i) {
    double* zi = &z[static_cast<std::size_t>(i) * kd];
    zi[samples[i].group] = 1.0;
    for (int j = 0; j < kNumFeatures; ++j) {
      zi[num_groups + j] = models[samples[i].group].Standardise(samples[i].x[j], j);
    }
  }
  // Step from the curvature bound of the mean softmax loss (1/2 E|z|^2).
  double z2 = 0;
  for (int i = 0; i < n; ++i) {
    double s = 0;
    for (int d = 0; d < kd; ++d)
      s += z[static_cast<std::size_t>(i) * kd + d] * z[static_cast<std::size_t>(i) * kd + d];
    z2 += samples[i].weight / total * s;
  }
  const double step = options.step / (0.5 * z2 + options.l2);
  const int kw = kNumModelClasses * kd;
  std::vector<double> w(kw, 0.0), velocity(kw, 0.0), grad(kw, 0.0), look(kw, 0.0);
  const double momentum = 0.9;
  for (int it = 0; it < options.iterations; ++it) {
    // Nesterov: gradient at the look-ahead point.
    for (int q = 0; q < kw; ++q) look[q] = w[q] + momentum * velocity[q];
    std::fill(grad.begin(), grad.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      const double* zi = &z[static_cast<std::size_t>(i) * kd];
      ClassProbabilities a{};
      for (int k = 0; k < kNumModelClasses; ++k) {
        double s = 0;
        for (int d = 0; d < kd; ++d) s += look[k * kd + d] * zi[d];
        a[k] = s;
      }
      const ClassProbabilities p = Softmax(a);
      const double wi = samples[i].weight / total;
      for (int k = 0; k < kNumModelClasses; ++k) {
        const double r = wi * (p[k] - (samples[i].label == k ? 1.0 : 0.0));
        for (int d = 0; d < kd; ++d) grad[k * kd + d] += r * zi[d];
      }
    }
    for (int k = 0; k < kNumModelClasses; ++k) {
      for (int d = num_groups; d < kd; ++d) grad[k * kd + d] += options.l2 * look[k * kd + d];
    }
    for (int q = 0; q < kw; ++q) {
      velocity[q] = momentum * velocity[q] - step * grad[q];
      w[q] += velocity[q];
    }
  }
  for (int g = 0; g < num_groups; ++g) {
    LogisticModel& m = models[g];
    for (int k = 0; k < kNumModelClasses; ++k) {
      m.weights[k][0] = w[k * kd + g];
      for (int j = 0; j < kNumFeatures; ++j) m.weights[k][1 + j] = w[k * kd + num_groups + j];
    }
    m.trained = true;
  }
  return models;
}

LogisticModel TrainLogistic(const std::vector<TrainingSample>& samples,
                            const TrainOptions& options) {
  std::vector<TrainingSample> one = samples;
  for (TrainingSample& s : one) s.group = 0;
  return TrainLogisticGroups(one, 1, options).front();
}

ClassProbabilities TrackletEvidence::Probabilities(double temperature) const {
  ClassProbabilities p{};
  if (frames == 0) {
    p.fill(1.0 / kNumModelClasses);
    return p;
  }
  ClassProbabilities z{};
  for (int k = 0; k < kNumModelClasses; ++k) z[k] = sum_log[k] / frames / temperature;
  return Softmax(z);
}

void ClassifierOptions::Check() const {
  Require(min_evidence_frames >= 1, "ClassifierOptions", "min_evidence_frames", "must be >= 1");
  Require(min_class_probability >= 0 && min_class_probability <= 1, "ClassifierOptions",
          "min_class_probability", "must be in [0, 1]");
  Require(forget_after_frames >= 1, "ClassifierOptions", "forget_after_frames", "must be >= 1");
}

Classification Decide(const ClassProbabilities& p, int evidence_frames,
                      const ClassifierOptions& options) {
  Classification c;
  c.probabilities = p;
  c.evidence_frames = evidence_frames;
  const int best = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
  const double named = std::max({p[kModelDrone], p[kModelBird], p[kModelAircraft]});
  if (evidence_frames >= options.min_evidence_frames && best != kModelClutter &&
      p[best] >= options.min_class_probability) {
    c.target_class = static_cast<TargetClass>(best);
    c.score = p[best];
  } else {
    c.target_class = TargetClass::kUnknown;
    c.score = 1.0 - named;
  }
  return c;
}

bool FrameHasColour(const cv::Mat& frame) {
  if (frame.channels() < 3) return false;
  // A sparse grid: any pixel whose channels differ by more than 2 levels.
  const int step_y = std::max(1, frame.rows / 32), step_x = std::max(1, frame.cols / 32);
  int coloured = 0, seen = 0;
  for (int y = 0; y < frame.rows; y += step_y) {
    const std::uint8_t* row = frame.ptr<std::uint8_t>(y);
    for (int x = 0; x < frame.cols; x += step_x) {
      const std::uint8_t* px = row + x * frame.channels();
      const int lo = std::min({px[0], px[1], px[2]}), hi = std::max({px[0], px[1], px[2]});
      coloured += hi - lo > 2 ? 1 : 0;
      ++seen;
    }
  }
  return coloured * 20 > seen;  // more than 5 % of the samples
}

CameraClassifier::CameraClassifier(const ClassifierModel& model, ClassifierOptions options)
    : model_(model),
      options_((options.Check(), options)),
      features_(model.features, options.forget_after_frames) {
  if (options_.modality != ClassifierOptions::ModalityChoice::kAuto) {
    modality_ = ResolveModality(options_.modality, cv::Mat());
    modality_set_ = true;
  }
}

std::vector<Classification> CameraClassifier::Process(const cv::Mat& frame,
                                                      const std::vector<Candidate>& candidates) {
  if (frame.empty() || frame.depth() != CV_8U) {
    throw InputError("classifier: expected a non-empty 8-bit frame");
  }
  if (!modality_set_) {
    modality_ = ResolveModality(options_.modality, frame);
    modality_set_ = true;
  }
  ++frame_;
  const LogisticModel& lm = model_.modality[static_cast<int>(modality_)];
  features_.Process(frame, candidates, &has_features_, &x_);
  std::vector<Classification> out(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const int id = candidates[i].tracklet;
    if (id < 0) {
      out[i] = Decide(TrackletEvidence{}.Probabilities(1.0), 0, options_);
      continue;
    }
    Evidence& entry = evidence_[id];
    entry.last_frame = frame_;
    TrackletEvidence& e = entry.evidence;
    if (lm.trained && has_features_[i]) e.Add(lm.LogProbabilities(x_[i]));
    out[i] = Decide(e.Probabilities(lm.temperature), e.frames, options_);
    out[i].tracklet = id;
  }
  for (auto it = evidence_.begin(); it != evidence_.end();) {
    if (frame_ - it->second.last_frame > options_.forget_after_frames) {
      it = evidence_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

void SaveClassifier(const ClassifierModel& model, const std::string& path) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "%YAML:1.0\n---\n";
    out << "format: " << kFormat << "\n";
    out << "description: \"" << model.description << "\"\n";
    const FeatureOptions& f = model.features;
    out << "features:\n";
    out << "   window_frames: " << f.window_frames << "\n";
    out << "   min_observations: " << f.min_observations << "\n";
    out << "   fps: " << Number(f.fps) << "\n";
    out << "   band_lo_hz: " << Number(f.band_lo_hz) << "\n";
    out << "   band_hi_hz: " << Number(f.band_hi_hz) << "\n";
    out << "   edge_margin_px: " << Number(f.edge_margin_px) << "\n";
    out << "   edge_margin_rel: " << Number(f.edge_margin_rel) << "\n";
    out << "   names: [";
    for (int j = 0; j < kNumFeatures; ++j) out << (j ? ", " : " ") << FeatureNames()[j];
    out << " ]\n";
    out << "classes: [ drone, bird, aircraft, clutter ]\n";
    for (int mi = 0; mi < kNumModalities; ++mi) {
      const LogisticModel& m = model.modality[mi];
      out << ModalityName(static_cast<Modality>(mi)) << ":\n";
      out << "   trained: " << (m.trained ? 1 : 0) << "\n";
      out << "   detector_adaptive_radius: " << (model.detector[mi].adaptive_radius ? 1 : 0)
          << "\n";
      // Written only when on: the models of before read the same.
      if (model.detector[mi].point_targets) out << "   detector_point_targets: 1\n";
      out << "   temperature: " << Number(m.temperature) << "\n";
      WriteSeq(out, "mean", m.mean.data(), kNumFeatures, "   ");
      WriteSeq(out, "scale", m.scale.data(), kNumFeatures, "   ");
      for (int k = 0; k < kNumModelClasses; ++k) {
        const std::string key = std::string("weights_") + kModelClassNames[k];
        WriteSeq(out, key.c_str(), m.weights[k].data(), kNumFeatures + 1, "   ");
      }
    }
  });
}

ClassifierModel LoadClassifier(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": classifier model not found");
  const std::string text = ReadWholeFile(path);
  ClassifierModel model;
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw InputError(path + ": not a classifier model (unreadable)");
    const cv::FileNode root = fs.root();
    const std::string format = root["format"].empty() || !root["format"].isString()
                                   ? std::string()
                                   : static_cast<std::string>(root["format"]);
    if (format != kFormat && format != kFormat1) {
      throw InputError(path + ": not a classifier model (format is not " + std::string(kFormat) +
                       ")");
    }
    const int groups = format == kFormat1 ? 2 : kNumModalities;
    if (!root["description"].empty())
      model.description = static_cast<std::string>(root["description"]);
    const cv::FileNode f = root["features"];
    if (f.empty() || !f.isMap()) throw InputError(path + ": features missing");
    const cv::FileNode names = f["names"];
    if (names.empty() || !names.isSeq() || static_cast<int>(names.size()) != kNumFeatures) {
      throw InputError(path + ": features.names must list the " + std::to_string(kNumFeatures) +
                       " features of this build");
    }
    for (int j = 0; j < kNumFeatures; ++j) {
      if (static_cast<std::string>(names[j]) != FeatureNames()[j]) {
        throw InputError(path + ": feature " + std::to_string(j) + " is " +
                         static_cast<std::string>(names[j]) + ", this build expects " +
                         FeatureNames()[j]);
      }
    }
    const std::string fw = path + ": features";
    model.features.window_frames = static_cast<int>(ReadReal(f, "window_frames", fw));
    model.features.min_observations = static_cast<int>(ReadReal(f, "min_observations", fw));
    model.features.fps = ReadReal(f, "fps", fw);
    model.features.band_lo_hz = ReadReal(f, "band_lo_hz", fw);
    model.features.band_hi_hz = ReadReal(f, "band_hi_hz", fw);
    model.features.edge_margin_px = ReadReal(f, "edge_margin_px", fw);
    model.features.edge_margin_rel = ReadReal(f, "edge_margin_rel", fw);
    try {
      model.features.Check();
    } catch (const std::invalid_argument& e) {
      throw InputError(path + ": " + e.what());
    }
    for (int mi = 0; mi < groups; ++mi) {
      const char* name = ModalityName(static_cast<Modality>(mi));
      const cv::FileNode n = root[name];
      const std::string where = path + ": " + name;
      if (n.empty() || !n.isMap()) throw InputError(where + " missing");
      LogisticModel& m = model.modality[mi];
      m.trained = ReadReal(n, "trained", where) != 0;
      if (format == kFormat) {
        model.detector[mi].adaptive_radius = ReadFlag(n, "detector_adaptive_radius", where);
        // Written only when on (models before it have none).
        model.detector[mi].point_targets = ReadFlag(n, "detector_point_targets", where, 0);
      }
      m.temperature = ReadReal(n, "temperature", where);
      if (!(m.temperature > 0)) throw InputError(where + ": temperature must be > 0");
      const std::vector<double> mean = ReadSeq(n, "mean", kNumFeatures, where);
      const std::vector<double> scale = ReadSeq(n, "scale", kNumFeatures, where);
      for (int j = 0; j < kNumFeatures; ++j) {
        m.mean[j] = mean[j];
        m.scale[j] = scale[j];
        if (!(scale[j] > 0)) throw InputError(where + ": scale must be > 0");
      }
      for (int k = 0; k < kNumModelClasses; ++k) {
        const std::string key = std::string("weights_") + kModelClassNames[k];
        const std::vector<double> w = ReadSeq(n, key.c_str(), kNumFeatures + 1, where);
        std::copy(w.begin(), w.end(), m.weights[k].begin());
      }
    }
  } catch (const cv::Exception& e) {
    throw InputError(path + ": corrupt classifier model (" + e.err + ")");
  }
  return model;
}

}  // namespace skywatch
