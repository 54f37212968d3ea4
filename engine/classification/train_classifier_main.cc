// skywatch_train_classifier: trains the tracklet classifier on labelled clips
// (the Halmstad class clips) and reports its leave-one-clip-out confusion
// per modality (docs/classification.md "Training").
//
//   skywatch_train_classifier --data DIR [--out model.yml] [--report report.md]
//                             [--dev DIR] [--first-frame 30]
//
// DIR holds index.csv (clip,modality,...) and <clip>.mp4 / <clip>.csv. The
// detector runs with its default options (DetectorOptions{}) or, for the
// modalities --adaptive-radius names, with the adaptive radius (recorded in
// the model: the run time detects those cameras with it), the features and
// the classifier with theirs. The simulator's mono renders train the
// mono-visible group, its colour renders the visible one. --dev DIR scores V_DRONE_106 and
// IR_DRONE_145 of DIR with the trained model through the online path
// (Detector + CameraClassifier). Deterministic: the same data give a
// byte-identical model. Exit 2 with one line on stderr for bad input.
// Experiments (docs/classification.md "Tried"): --augment-scale S,... also
// records every real clip resized by S (trained on with its clip, never
// scored); --forest TREES cross-validates an OpenCV random forest instead of
// the logistic regression, --boost ROUNDS gradient boosting (OpenCV Boost, one
// against the rest per class); both write their report only (no model).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/ml.hpp>

#include "engine/classification/classifier.h"
#include "engine/classification/labelled_clips.h"
#include "engine/classification/simulated_clips.h"
#include "engine/core/atomic_file.h"
#include "engine/core/csv_reader.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

struct Args {
  std::string data, out, report, dev;
  double l2 = TrainOptions{}.l2;
  // Features left out per modality (Modality order); the defaults are the
  // documented configuration (docs/classification.md "Decisions").
  std::array<std::vector<std::string>, kNumModalities> drop{};
  int window = FeatureOptions{}.window_frames;
  std::string dump;       // per-row features as CSV (analysis)
  bool sweep = false;     // print a summary per (l2, feature set) and stop
  long first_frame = 30;  // the 31st frame: the detector's start-up is left out
  // Simulator renders (preset, seed): trained on, and held out (scored only).
  std::vector<std::pair<std::string, std::uint64_t>> sim, sim_test;
  // Share of each class's weight (per modality) that the simulator's clips
  // take when both sources have that class; the Halmstad clips take the rest.
  double sim_weight = 0.5;
  // Weight of a class that only the renders have in a modality (the
  // mono-visible group), relative to a class of the real clips.
  double render_only_weight = 1.0;
  // Per modality: the detector's sensitive mode for that modality's clips
  // (recorded in the model, ModelDetectorOptions).
  std::array<bool, kNumModalities> adaptive_radius{};
  std::array<bool, kNumModalities> point_targets{};
  // Experiment (cross-validation only): a random forest of this many trees
  // (OpenCV ml RTrees) instead of the logistic regression; 0 = off.
  int forest_trees = 0;
  int forest_depth = 8;
  int forest_min_samples = 20;
  // Experiment (cross-validation only): gradient boosting (OpenCV ml Boost,
  // Gentle AdaBoost, one against the rest per class) of this many trees of
  // boost_depth; 0 = off.
  int boost_rounds = 0;
  int boost_depth = 1;
  // Every real clip also recorded at these scales (resized frames and boxes:
  // the same flight farther away), trained on with its clip, never scored.
  std::vector<double> augment_scales;
};

// "visible,mono-visible" / "all" -> the modalities named.
std::array<bool, kNumModalities> ParseModalityList(const std::string& key,
                                                   const std::string& text) {
  std::array<bool, kNumModalities> out{};
  if (text == "all") {
    out.fill(true);
    return out;
  }
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    Modality m;
    if (!ParseModality(name, &m))
      throw InputError(key + ": '" + name + "' is not visible, thermal, mono-visible (or all)");
    out[static_cast<int>(m)] = true;
  }
  return out;
}

// "PRESET:SEED,SEED,..." -> one (preset, seed) per seed.
void ParseSimList(const std::string& key, const std::string& text,
                  std::vector<std::pair<std::string, std::uint64_t>>* out) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0)
    throw InputError(key + ": expected PRESET:SEED,SEED,... (got '" + text + "')");
  std::stringstream ss(text.substr(colon + 1));
  std::string seed;
  while (std::getline(ss, seed, ',')) {
    if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos)
      throw InputError(key + ": bad seed '" + seed + "' in '" + text + "'");
    out->emplace_back(text.substr(0, colon), std::stoull(seed));
  }
}

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(k + ": needs a value");
      return argv[++i];
    };
    if (k == "--data") {
      a.data = value();
    } else if (k == "--out") {
      a.out = value();
    } else if (k == "--report") {
      a.report = value();
    } else if (k == "--dev") {
      a.dev = value();
    } else if (k == "--l2") {
      a.l2 = std::stod(value());
    } else if (k.rfind("--drop-", 0) == 0) {
      Modality m;
      if (!ParseModality(k.substr(7), &m)) throw InputError("unknown argument " + k);
      auto& list = a.drop[static_cast<int>(m)];
      list.clear();
      std::stringstream ss(value());
      std::string name;
      while (std::getline(ss, name, ',')) {
        if (!name.empty()) list.push_back(name);
      }
    } else if (k == "--window") {
      a.window = std::stoi(value());
    } else if (k == "--dump") {
      a.dump = value();
    } else if (k == "--sweep") {
      a.sweep = true;
    } else if (k == "--sim" || k == "--sim-test") {
      ParseSimList(k, value(), k == "--sim" ? &a.sim : &a.sim_test);
    } else if (k == "--sim-weight") {
      a.sim_weight = std::stod(value());
      if (!(a.sim_weight >= 0 && a.sim_weight <= 1)) throw InputError("--sim-weight: in [0, 1]");
    } else if (k == "--render-only-weight") {
      a.render_only_weight = std::stod(value());
      if (!(a.render_only_weight > 0 && a.render_only_weight <= 1))
        throw InputError("--render-only-weight: in (0, 1]");
    } else if (k == "--adaptive-radius") {
      a.adaptive_radius = ParseModalityList(k, value());
    } else if (k == "--point-targets") {
      a.point_targets = ParseModalityList(k, value());
    } else if (k == "--augment-scale") {
      std::stringstream ss(value());
      std::string v;
      while (std::getline(ss, v, ',')) {
        const double f = std::stod(v);
        if (!(f > 0.1 && f <= 4 && f != 1)) throw InputError("--augment-scale: in (0.1, 4], not 1");
        a.augment_scales.push_back(f);
      }
    } else if (k == "--forest") {
      a.forest_trees = std::stoi(value());
    } else if (k == "--forest-depth") {
      a.forest_depth = std::stoi(value());
    } else if (k == "--forest-min-samples") {
      a.forest_min_samples = std::stoi(value());
    } else if (k == "--boost") {
      a.boost_rounds = std::stoi(value());
    } else if (k == "--boost-depth") {
      a.boost_depth = std::stoi(value());
    } else if (k == "--first-frame") {
      a.first_frame = std::stol(value());
    } else if (k == "--help" || k == "-h") {
      std::cout << "skywatch_train_classifier --data DIR [--out model.yml] [--report report.md]"
                   " [--dev DIR] [--first-frame 30] [--sim PRESET:SEEDS]... [--sim-test"
                   " PRESET:SEEDS]... [--sim-weight 0.5] [--adaptive-radius MODALITY,...|all]"
                   " [--point-targets MODALITY,...|all]"
                   " [--augment-scale S,...] [--forest TREES [--forest-depth 8]"
                   " [--forest-min-samples 20]] [--boost ROUNDS [--boost-depth 1]]\n";
      std::exit(0);
    } else {
      throw InputError("unknown argument " + k);
    }
  }
  if (a.data.empty()) throw InputError("--data DIR is required");
  return a;
}

struct ClipEntry {
  std::string name;
  Modality modality;
};

std::vector<ClipEntry> ReadIndex(const std::string& dir) {
  const std::string path = dir + "/index.csv";
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read");
  CsvReader csv(in, path);
  csv.ReadHeader({"clip", "modality"});
  std::vector<ClipEntry> out;
  while (csv.Next()) {
    const std::string m = csv.Text("modality");
    Modality modality = Modality::kVisible;
    if (m == "IR") {
      modality = Modality::kThermal;
    } else if (m != "V" && !ParseModality(m, &modality)) {
      csv.Fail("modality must be V, IR, visible, thermal or mono-visible");
    }
    out.push_back({csv.Text("clip"), modality});
  }
  // Sorted by name: the result does not depend on the index's row order.
  std::sort(out.begin(), out.end(),
            [](const ClipEntry& a, const ClipEntry& b) { return a.name < b.name; });
  return out;
}

using Dropped = std::array<std::vector<int>, kNumModalities>;  // feature indices per modality

// The shared weights of features a modality leaves out are zero in its model
// (it was trained with them constant, so this is exactly what it learnt).
void ZeroDropped(const Dropped& dropped, std::vector<LogisticModel>* models) {
  for (int mi = 0; mi < kNumModalities; ++mi) {
    for (int j : dropped[mi]) {
      for (auto& w : (*models)[mi].weights) w[1 + j] = 0;
    }
  }
}

// Training rows: with features, from first_frame on, every third frame
// (consecutive windows overlap by 29 of 30 frames; a third of them keeps the
// training time of the 43 folds at about a minute).
bool Sampled(const CandidateRow& r, long first_frame) {
  return r.has_features && r.frame >= first_frame && r.frame % 3 == 0;
}

// Where the training clips come from: the clips of the simulator's renders
// (the others are the labelled real clips).
using SimulatedSet = std::set<const ClipRecord*>;

// Class-balanced samples of the given clips, grouped by modality: in each
// modality every class (drone, bird, aircraft, clutter) weighs the same in
// total; within a class the simulator's clips take `sim_weight` of it when
// the real clips have that class too, `render_only_weight` of what a real
// class weighs when they do not (the mono-visible group: its weight in the
// shared feature weights), and within a source every clip weighs the same.
std::vector<TrainingSample> Samples(const std::vector<const ClipRecord*>& clips, long first_frame,
                                    const Dropped& dropped, const SimulatedSet& simulated,
                                    double sim_weight, double render_only_weight) {
  std::map<std::pair<int, int>, long> rows_of;  // (clip, class) -> rows
  for (int c = 0; c < static_cast<int>(clips.size()); ++c) {
    for (const CandidateRow& r : clips[c]->rows) {
      if (Sampled(r, first_frame)) ++rows_of[{c, r.label}];
    }
  }
  auto is_sim = [&](int c) { return simulated.count(clips[c]) ? 1 : 0; };
  std::map<std::array<int, 3>, int> clips_of;  // (modality, class, source) -> clips
  for (const auto& [key, n] : rows_of)
    ++clips_of[{static_cast<int>(clips[key.first]->modality), key.second, is_sim(key.first)}];
  // The share of a (modality, class) that one source's clips take.
  auto source_share = [&](int group, int label, int sim) {
    const bool both = clips_of.count({group, label, 0}) && clips_of.count({group, label, 1});
    if (!both) return sim ? render_only_weight : 1.0;
    return sim ? sim_weight : 1.0 - sim_weight;
  };
  // Clutter (candidates on no labelled object) weighs at most what the
  // drones weigh, and less when it is rarer than them: it is a catch-all
  // whose rate is the detector's, not a class of target (thermal: a few dozen
  // rows from two clips would otherwise weigh as much as all the drones).
  std::array<long, kNumModalities> drone_rows{}, clutter_rows{};
  for (const auto& [key, n] : rows_of) {
    const int g = static_cast<int>(clips[key.first]->modality);
    if (key.second == kModelDrone) drone_rows[g] += n;
    if (key.second == kModelClutter) clutter_rows[g] += n;
  }
  std::vector<TrainingSample> out;
  for (int c = 0; c < static_cast<int>(clips.size()); ++c) {
    const int group = static_cast<int>(clips[c]->modality);
    const double clutter_weight =
        drone_rows[group] > 0
            ? std::min(1.0, static_cast<double>(clutter_rows[group]) / drone_rows[group])
            : 1.0;
    for (const CandidateRow& r : clips[c]->rows) {
      if (!Sampled(r, first_frame)) continue;
      TrainingSample s;
      s.x = r.x;
      for (int j : dropped[group]) s.x[j] = 0;  // constant: no weight from this modality
      s.label = r.label;
      s.group = group;
      s.weight =
          source_share(group, r.label, is_sim(c)) /
          (static_cast<double>(rows_of[{c, r.label}]) * clips_of[{group, r.label, is_sim(c)}]);
      if (r.label == kModelClutter) s.weight *= clutter_weight;
      out.push_back(s);
    }
  }
  return out;
}

// Class-balanced mean negative log-likelihood of the settled probabilities.
double BalancedNll(const std::vector<const ClipRecord*>& clips,
                   const std::vector<RowLogProbabilities>& log_p, double temperature,
                   const ClassifierOptions& options, long first_frame) {
  std::array<double, kNumModelClasses> sum{}, n{};
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const auto calls = ReplayClassifications(*clips[c], log_p[c], temperature, options);
    for (std::size_t i = 0; i < calls.size(); ++i) {
      const CandidateRow& r = clips[c]->rows[i];
      if (r.frame < first_frame || calls[i].evidence_frames == 0) continue;
      sum[r.label] -= std::log(std::max(calls[i].probabilities[r.label], 1e-12));
      n[r.label] += 1;
    }
  }
  double total = 0;
  int classes = 0;
  for (int k = 0; k < kNumModelClasses; ++k) {
    if (n[k] > 0) {
      total += sum[k] / n[k];
      ++classes;
    }
  }
  return classes ? total / classes : 0;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Fraction(long a, long b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f (%ld/%ld)", b ? static_cast<double>(a) / b : 0.0, a, b);
  return buf;
}

void PrintScore(std::ostream& out, const std::string& title, const ClipScore& s) {
  static const char* kTrue[3] = {"drone", "bird", "aircraft"};
  out << "\n### " << title << "\n\n";
  out << "| labelled box \\ call | drone | bird | aircraft | unknown | not detected |\n";
  out << "| --- | --- | --- | --- | --- | --- |\n";
  for (int t = 0; t < 3; ++t) {
    out << "| " << kTrue[t] << " (" << s.boxes[t] << ")";
    for (int c = 0; c < 5; ++c) out << " | " << s.confusion[t][c];
    out << " |\n";
  }
  out << "| no labelled object (candidates) (" << s.clutter_candidates << ")";
  for (int c = 0; c < 4; ++c) out << " | " << s.clutter_calls[c];
  out << " | - |\n\n";
  const long detected_drones = s.boxes[0] - s.confusion[0][4];
  out << "- drone boxes called drone (any matched candidate): "
      << Fraction(s.called_drone[0], s.boxes[0]) << "; detection recall "
      << Fraction(detected_drones, s.boxes[0]) << "; of the detected, called drone "
      << Fraction(s.called_drone[0], detected_drones) << "\n";
  out << "- bird boxes called drone: " << Fraction(s.called_drone[1], s.boxes[1])
      << "; aircraft boxes called drone: " << Fraction(s.called_drone[2], s.boxes[2])
      << "; both: " << Fraction(s.called_drone[1] + s.called_drone[2], s.boxes[1] + s.boxes[2])
      << "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f",
                s.scored_frames ? static_cast<double>(s.clutter_calls[0]) / s.scored_frames : 0.0);
  out << "- drone calls on no labelled object: " << s.clutter_calls[0] << " in " << s.scored_frames
      << " frames = " << buf << " a frame\n";
  std::snprintf(buf, sizeof buf, "%.4f", s.DronePrecision());
  out << "- precision of the drone calls: " << buf << "\n";
}

// One model per modality (shared feature weights, per-modality
// standardisation and biases); a modality without samples stays untrained.
std::vector<LogisticModel> TrainModalities(std::vector<TrainingSample> samples,
                                           const TrainOptions& train, const Dropped& dropped) {
  std::array<int, kNumModalities> index;
  index.fill(-1);
  for (const TrainingSample& x : samples) index[x.group] = 0;
  int groups = 0;
  for (int& i : index) {
    if (i == 0) i = groups++;
  }
  for (TrainingSample& x : samples) x.group = index[x.group];
  const std::vector<LogisticModel> trained = TrainLogisticGroups(samples, groups, train);
  std::vector<LogisticModel> out(kNumModalities);
  for (int mi = 0; mi < kNumModalities; ++mi) {
    if (index[mi] >= 0) out[mi] = trained[index[mi]];
  }
  ZeroDropped(dropped, &out);
  return out;
}

// Experiment: an OpenCV random forest over the features and the group's
// one-hot code (deterministic: RTrees seeds its own RNG), votes as
// probabilities ((votes + 0.5) / (trees + 2)).
struct Forest {
  cv::Ptr<cv::ml::RTrees> trees;
  int count = 0;
};
cv::Mat ForestRow(const FeatureVector& x, int group, const std::vector<int>& dropped) {
  cv::Mat row(1, kNumFeatures + kNumModalities, CV_32F, cv::Scalar(0));
  for (int j = 0; j < kNumFeatures; ++j) row.at<float>(j) = static_cast<float>(x[j]);
  for (int j : dropped) row.at<float>(j) = 0;
  row.at<float>(kNumFeatures + group) = 1;
  return row;
}
Forest TrainForest(const std::vector<TrainingSample>& samples, const Args& args) {
  cv::Mat x(static_cast<int>(samples.size()), kNumFeatures + kNumModalities, CV_32F);
  cv::Mat y(static_cast<int>(samples.size()), 1, CV_32S),
      w(static_cast<int>(samples.size()), 1, CV_32F);
  double total = 0;
  for (const TrainingSample& s : samples) total += s.weight;
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    ForestRow(samples[i].x, samples[i].group, {}).copyTo(x.row(i));
    y.at<int>(i) = samples[i].label;
    w.at<float>(i) = static_cast<float>(samples[i].weight / total * samples.size());
  }
  cv::Mat var_type(1, kNumFeatures + kNumModalities + 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
  var_type.at<uchar>(kNumFeatures + kNumModalities) = cv::ml::VAR_CATEGORICAL;
  auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y, cv::noArray(), cv::noArray(), w,
                                        var_type);
  Forest f;
  f.trees = cv::ml::RTrees::create();
  f.trees->setMaxDepth(args.forest_depth);
  f.trees->setMinSampleCount(args.forest_min_samples);
  f.trees->setCVFolds(0);
  f.trees->setUseSurrogates(false);
  f.trees->setActiveVarCount(0);
  f.trees->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, args.forest_trees, 0));
  f.trees->train(data);
  f.count = args.forest_trees;
  return f;
}
RowLogProbabilities ScoreForest(const Forest& f, const ClipRecord& clip,
                                const std::vector<int>& dropped) {
  RowLogProbabilities out(clip.rows.size());
  std::vector<int> index;
  cv::Mat x;
  for (std::size_t i = 0; i < clip.rows.size(); ++i) {
    if (!clip.rows[i].has_features) continue;
    index.push_back(static_cast<int>(i));
    x.push_back(ForestRow(clip.rows[i].x, static_cast<int>(clip.modality), dropped));
  }
  if (index.empty()) return out;
  cv::Mat votes;
  f.trees->getVotes(x, votes, 0);  // row 0: the class labels, then one row per sample
  for (std::size_t r = 0; r < index.size(); ++r) {
    ClassProbabilities p;
    p.fill(0.5);
    for (int c = 0; c < votes.cols; ++c) {
      const int label = votes.at<int>(0, c);
      if (label >= 0 && label < kNumModelClasses)
        p[label] += votes.at<int>(static_cast<int>(r) + 1, c);
    }
    for (double& v : p) v = std::log(v / (f.count + 2.0));
    out[static_cast<std::size_t>(index[r])] = p;
  }
  return out;
}

// Experiment: gradient boosting, one Gentle AdaBoost model per class
// against the rest (OpenCV's Boost is two-class), over the rows of
// ForestRow; its raw output F_k (half the log-odds of class k) gives the
// per-row log-probabilities log softmax(2 F).
struct Boosted {
  std::array<cv::Ptr<cv::ml::Boost>, kNumModelClasses> one_vs_rest;
};
Boosted TrainBoost(const std::vector<TrainingSample>& samples, const Args& args) {
  const int n = static_cast<int>(samples.size());
  cv::Mat x(n, kNumFeatures + kNumModalities, CV_32F), w(n, 1, CV_32F);
  double total = 0;
  for (const TrainingSample& s : samples) total += s.weight;
  for (int i = 0; i < n; ++i) {
    ForestRow(samples[i].x, samples[i].group, {}).copyTo(x.row(i));
    w.at<float>(i) = static_cast<float>(samples[i].weight / total * n);
  }
  cv::Mat var_type(1, kNumFeatures + kNumModalities + 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
  var_type.at<uchar>(kNumFeatures + kNumModalities) = cv::ml::VAR_CATEGORICAL;
  Boosted b;
  for (int k = 0; k < kNumModelClasses; ++k) {
    cv::Mat y(n, 1, CV_32S);
    for (int i = 0; i < n; ++i) y.at<int>(i) = samples[i].label == k ? 1 : 0;
    auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y, cv::noArray(), cv::noArray(), w,
                                          var_type);
    b.one_vs_rest[k] = cv::ml::Boost::create();
    b.one_vs_rest[k]->setBoostType(cv::ml::Boost::GENTLE);
    b.one_vs_rest[k]->setWeakCount(args.boost_rounds);
    b.one_vs_rest[k]->setMaxDepth(args.boost_depth);
    b.one_vs_rest[k]->setWeightTrimRate(0);
    b.one_vs_rest[k]->setUseSurrogates(false);
    b.one_vs_rest[k]->setCVFolds(0);
    b.one_vs_rest[k]->train(data);
  }
  return b;
}
RowLogProbabilities ScoreBoost(const Boosted& b, const ClipRecord& clip,
                               const std::vector<int>& dropped) {
  RowLogProbabilities out(clip.rows.size());
  for (std::size_t i = 0; i < clip.rows.size(); ++i) {
    if (!clip.rows[i].has_features) continue;
    const cv::Mat row = ForestRow(clip.rows[i].x, static_cast<int>(clip.modality), dropped);
    ClassProbabilities z;
    for (int k = 0; k < kNumModelClasses; ++k) {
      // RAW_OUTPUT: the sum of the trees' responses, > 0 for the label 1.
      z[k] = 2.0 * b.one_vs_rest[k]->predict(row, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    }
    const double m = *std::max_element(z.begin(), z.end());
    double sum = 0;
    for (double v : z) sum += std::exp(v - m);
    for (int k = 0; k < kNumModelClasses; ++k) out[i][k] = z[k] - m - std::log(sum);
  }
  return out;
}

struct CrossValidation {
  // Every held-out clip in unit order (deterministic sums) and its
  // out-of-fold log-probabilities.
  std::vector<const ClipRecord*> clips;
  std::vector<RowLogProbabilities> oof;
  const RowLogProbabilities& Of(const ClipRecord* c) const {
    return oof[static_cast<std::size_t>(std::find(clips.begin(), clips.end(), c) - clips.begin())];
  }
};

using MakeSamples =
    std::function<std::vector<TrainingSample>(const std::vector<const ClipRecord*>&)>;
// Clips held out together: one real clip, or the cameras of one render (they
// see the same objects at the same time).
using Unit = std::vector<const ClipRecord*>;

// Leave-one-unit-out over `units` (all modalities pooled: shared weights,
// per-modality standardisation and biases), `always` (the colour renders)
// in every fold's training; the temperature per modality from the
// out-of-fold outputs of that modality's held-out clips.
CrossValidation CrossValidate(const std::vector<Unit>& units,
                              const std::vector<const ClipRecord*>& always,
                              const MakeSamples& samples, const TrainOptions& train,
                              const Dropped& dropped, const ClassifierOptions& options,
                              long first_frame, std::array<double, kNumModalities>* temperature,
                              std::array<double, kNumModalities>* nll, const Args& args,
                              const std::set<const ClipRecord*>& unscored) {
  CrossValidation cv;
  for (std::size_t held = 0; held < units.size(); ++held) {
    std::vector<const ClipRecord*> rest;
    for (std::size_t u = 0; u < units.size(); ++u) {
      if (u != held) rest.insert(rest.end(), units[u].begin(), units[u].end());
    }
    rest.insert(rest.end(), always.begin(), always.end());
    if (args.boost_rounds > 0) {
      const Boosted boosted = TrainBoost(samples(rest), args);
      for (const ClipRecord* c : units[held]) {
        if (unscored.count(c)) continue;
        cv.clips.push_back(c);
        cv.oof.push_back(ScoreBoost(boosted, *c, dropped[static_cast<int>(c->modality)]));
      }
      continue;
    }
    if (args.forest_trees > 0) {
      const Forest forest = TrainForest(samples(rest), args);
      for (const ClipRecord* c : units[held]) {
        if (unscored.count(c)) continue;
        cv.clips.push_back(c);
        cv.oof.push_back(ScoreForest(forest, *c, dropped[static_cast<int>(c->modality)]));
      }
      continue;
    }
    const auto fold = TrainModalities(samples(rest), train, dropped);
    for (const ClipRecord* c : units[held]) {
      if (unscored.count(c)) continue;
      cv.clips.push_back(c);
      cv.oof.push_back(ScoreRows(*c, fold[static_cast<int>(c->modality)]));
    }
  }
  // Calibration: per modality the temperature of the settled probabilities
  // that minimises the class-balanced NLL of the out-of-fold outputs.
  for (int mi = 0; mi < kNumModalities; ++mi) {
    std::vector<const ClipRecord*> mine;
    std::vector<RowLogProbabilities> lp;
    for (std::size_t c = 0; c < cv.clips.size(); ++c) {
      if (static_cast<int>(cv.clips[c]->modality) == mi) {
        mine.push_back(cv.clips[c]);
        lp.push_back(cv.oof[c]);
      }
    }
    (*nll)[mi] = 1e300;
    (*temperature)[mi] = 1;
    if (mine.empty()) continue;
    for (int i = 0; i <= 36; ++i) {
      const double t = 0.25 * std::pow(2.0, i / 6.0);  // 0.25 .. 16
      const double v = BalancedNll(mine, lp, t, options, first_frame);
      if (v < (*nll)[mi]) {
        (*nll)[mi] = v;
        (*temperature)[mi] = t;
      }
    }
  }
  return cv;
}

int Run(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ClipEntry> index = ReadIndex(args.data);
  // Per modality the detector its clips are recorded with: the defaults, the
  // adaptive radius where --adaptive-radius names the modality. The model
  // records it (ModelDetectorOptions: the run time's detector for it).
  DetectorsByModality detectors;
  for (int mi = 0; mi < kNumModalities; ++mi) {
    detectors[mi].vibe.adaptive_radius = args.adaptive_radius[mi];
    detectors[mi].point_targets.enabled = args.point_targets[mi];
  }
  FeatureOptions features;
  features.window_frames = args.window;
  ClassifierOptions options;
  TrainOptions train;
  train.l2 = args.l2;
  Dropped dropped;
  for (int mi = 0; mi < kNumModalities; ++mi) {
    for (const std::string& name : args.drop[mi]) {
      const auto& names = FeatureNames();
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end())
        throw InputError("--drop-" + std::string(ModalityName(static_cast<Modality>(mi))) +
                         ": no feature " + name);
      dropped[mi].push_back(static_cast<int>(it - names.begin()));
    }
  }
  std::vector<ClipRecord> clips;
  for (const ClipEntry& e : index) {
    clips.push_back(RecordClip(e.name, args.data + "/" + e.name + ".mp4",
                               args.data + "/" + e.name + ".csv", e.modality,
                               detectors[static_cast<int>(e.modality)], features));
    std::cerr << e.name << ": " << clips.back().frames << " frames, " << clips.back().rows.size()
              << " candidates\n";
  }
  std::vector<ClipRecord> augmented;
  std::vector<std::size_t> augmented_of;  // index of the source clip
  for (double scale : args.augment_scales) {
    for (std::size_t i = 0; i < index.size(); ++i) {
      const ClipEntry& e = index[i];
      augmented.push_back(RecordClip(e.name + "@" + Number(scale),
                                     args.data + "/" + e.name + ".mp4",
                                     args.data + "/" + e.name + ".csv", e.modality,
                                     detectors[static_cast<int>(e.modality)], features, scale));
      augmented_of.push_back(i);
      std::cerr << augmented.back().name << ": " << augmented.back().rows.size() << " candidates\n";
    }
  }
  const std::set<const ClipRecord*> augmented_set = [&] {
    std::set<const ClipRecord*> out;
    for (const ClipRecord& c : augmented) out.insert(&c);
    return out;
  }();
  std::vector<const ClipRecord*> all;
  for (const ClipRecord& c : clips) all.push_back(&c);
  // The simulator's renders, every camera a clip: trained on, held out.
  auto render = [&](const std::vector<std::pair<std::string, std::uint64_t>>& list) {
    std::vector<SimulatedClip> out;
    for (const auto& [preset, seed] : list) {
      for (SimulatedClip& c : RecordSimulation(preset, seed, detectors, features)) {
        std::cerr << c.record.name << " (" << ModalityName(c.record.modality)
                  << "): " << c.record.frames << " frames, " << c.record.rows.size()
                  << " candidates\n";
        out.push_back(std::move(c));
      }
    }
    return out;
  };
  const std::vector<SimulatedClip> sim_train = render(args.sim);
  const std::vector<SimulatedClip> sim_test = render(args.sim_test);
  std::vector<const ClipRecord*> sim_all;
  for (const SimulatedClip& c : sim_train) sim_all.push_back(&c.record);
  const SimulatedSet simulated(sim_all.begin(), sim_all.end());
  // Held out in turn: every real clip, and the mono renders one render (all
  // its cameras) at a time; the colour renders are in every fold's training
  // (the visible group is scored on the real clips).
  std::vector<Unit> units;
  for (const ClipRecord* c : all) units.push_back({c});
  for (std::size_t a = 0; a < augmented.size(); ++a)
    units[augmented_of[a]].push_back(&augmented[a]);
  std::vector<const ClipRecord*> always;
  {
    std::map<std::string, std::size_t> unit_of;
    for (const ClipRecord* c : sim_all) {
      if (c->modality != Modality::kMonoVisible) {
        always.push_back(c);
        continue;
      }
      const std::string render = c->name.substr(0, c->name.rfind('-'));
      const auto it = unit_of.find(render);
      if (it == unit_of.end()) {
        unit_of[render] = units.size();
        units.push_back({c});
      } else {
        units[it->second].push_back(c);
      }
    }
  }

  const MakeSamples samples = [&](const std::vector<const ClipRecord*>& list) {
    return Samples(list, args.first_frame, dropped, simulated, args.sim_weight,
                   args.render_only_weight);
  };
  if (!args.dump.empty()) {
    WriteFileAtomically(args.dump, [&](std::ostream& out) {
      out << "clip,modality,frame,tracklet,label,x,y,w,h,area,score";
      for (const char* name : FeatureNames()) out << "," << name;
      out << "\n";
      std::vector<const ClipRecord*> listed = all;
      listed.insert(listed.end(), sim_all.begin(), sim_all.end());
      for (const SimulatedClip& c : sim_test) listed.push_back(&c.record);
      for (const ClipRecord* c : listed) {
        for (const CandidateRow& r : c->rows) {
          if (!r.has_features) continue;
          out << c->name << "," << ModalityName(c->modality) << "," << r.frame << ","
              << r.candidate.tracklet << "," << r.label << "," << r.candidate.x << ","
              << r.candidate.y << "," << r.candidate.w << "," << r.candidate.h << ","
              << r.candidate.area << "," << r.candidate.score;
          for (double v : r.x) out << "," << v;
          out << "\n";
        }
      }
    });
  }
  // Summary of one configuration: per modality the issue's three numbers.
  auto summary = [&](const CrossValidation& cv, const std::array<double, kNumModalities>& t,
                     const std::array<double, kNumModalities>& nll) {
    std::ostringstream out;
    for (int mi = 0; mi < kNumModalities; ++mi) {
      ClipScore total;
      for (std::size_t c = 0; c < cv.clips.size(); ++c) {
        const ClipRecord& clip = *cv.clips[c];
        if (static_cast<int>(clip.modality) != mi) continue;
        total.Add(ScoreClip(clip, ReplayClassifications(clip, cv.oof[c], t[mi], options),
                            args.first_frame));
      }
      if (total.scored_frames == 0) continue;
      const long det = total.boxes[0] - total.confusion[0][4];
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    " | %s T %.2f nll %.3f drone->drone %.3f (of detected %.3f) other->drone %.4f "
                    "off-object %.4f/frame prec %.3f",
                    ModalityName(static_cast<Modality>(mi)), t[mi], nll[mi],
                    static_cast<double>(total.called_drone[0]) / std::max(1L, total.boxes[0]),
                    det ? static_cast<double>(total.called_drone[0]) / det : 0.0,
                    static_cast<double>(total.called_drone[1] + total.called_drone[2]) /
                        std::max(1L, total.boxes[1] + total.boxes[2]),
                    static_cast<double>(total.clutter_calls[0]) / std::max(1L, total.scored_frames),
                    total.DronePrecision());
      out << buf;
    }
    return out.str();
  };
  if (args.sweep) {
    // The decision threshold on the cross-validated outputs (no retraining).
    std::array<double, kNumModalities> temp{}, nll{};
    const CrossValidation cv = CrossValidate(units, always, samples, train, dropped, options,
                                             args.first_frame, &temp, &nll, args, augmented_set);
    for (double p : {0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7}) {
      options.min_class_probability = p;
      std::cout << "min_class_probability " << p << summary(cv, temp, nll) << std::endl;
    }
    return 0;
  }
  std::ostringstream report;
  std::string detector_text;
  for (int mi = 0; mi < kNumModalities; ++mi) {
    detector_text += std::string(mi ? ", " : "") + ModalityName(static_cast<Modality>(mi)) +
                     (args.adaptive_radius[mi] ? " adaptive radius" : " defaults") +
                     (args.point_targets[mi] ? " + point targets" : "");
  }
  report << "# Classifier training report\n\nData: " << index.size()
         << " clips; detector DetectorOptions{} per modality (" << detector_text
         << "); scored from frame " << args.first_frame
         << " (0-based); leave-one-out over the real clips one at a time and the mono renders "
            "one render at a time (modalities pooled: shared weights, per-modality "
            "standardisation, biases and temperature).\n";
  if (!args.sim.empty()) {
    report << "\nSimulator renders (each camera a clip; mono renders train the mono-visible "
              "group, colour ones the visible group and are in every fold's training), taking "
           << Number(args.sim_weight)
           << " of each class's weight where both sources have it, and weighing "
           << Number(args.render_only_weight)
           << " of a real class where only they have it (the mono-visible group):";
    for (const auto& [preset, seed] : args.sim) report << " " << preset << ":" << seed;
    report << ".\n";
  }
  ClassifierModel model;
  model.features = features;
  std::string renders;
  for (const auto& [preset, seed] : args.sim) renders += " " + preset + ":" + std::to_string(seed);
  model.description =
      "skywatch_train_classifier on " + std::to_string(index.size()) +
      " Halmstad class clips (index.csv)" +
      (renders.empty()
           ? std::string()
           : " and the simulator's renders" + renders + " (sim weight " + Number(args.sim_weight) +
                 ", render-only weight " + Number(args.render_only_weight) + ")") +
      ", detector " + detector_text + ", leave-one-clip-out calibrated";
  std::array<double, kNumModalities> temperature{}, nll{};
  const CrossValidation cv =
      CrossValidate(units, always, samples, train, dropped, options, args.first_frame, &temperature,
                    &nll, args, augmented_set);
  std::cerr << "cross-validated:" << summary(cv, temperature, nll) << "\n";
  for (int mi = 0; mi < kNumModalities; ++mi) {
    report << "\nFeatures left out of the " << ModalityName(static_cast<Modality>(mi)) << " model:";
    for (const std::string& name : args.drop[mi]) report << " " << name;
    if (args.drop[mi].empty()) report << " none";
    report << ".\n";
  }
  for (int mi = 0; mi < kNumModalities; ++mi) {
    const Modality modality = static_cast<Modality>(mi);
    ClipScore total;
    std::ostringstream per_clip;
    per_clip << "\n| clip | boxes | detected | called own class | called drone | drone calls off "
                "objects |\n"
             << "| --- | --- | --- | --- | --- | --- |\n";
    int n = 0;
    for (std::size_t c = 0; c < cv.clips.size(); ++c) {
      const ClipRecord& clip = *cv.clips[c];
      if (clip.modality != modality) continue;
      ++n;
      const auto calls = ReplayClassifications(clip, cv.oof[c], temperature[mi], options);
      const ClipScore s = ScoreClip(clip, calls, args.first_frame);
      total.Add(s);
      long boxes = 0, detected = 0, own = 0, drone = 0;
      for (int t = 0; t < 3; ++t) {
        boxes += s.boxes[t];
        detected += s.boxes[t] - s.confusion[t][4];
        own += s.confusion[t][t];
        drone += s.called_drone[t];
      }
      per_clip << "| " << clip.name << " | " << boxes << " | " << Fraction(detected, boxes) << " | "
               << Fraction(own, boxes) << " | " << Fraction(drone, boxes) << " | "
               << s.clutter_calls[0] << " |\n";
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "temperature %.3f (balanced NLL %.4f)", temperature[mi],
                  nll[mi]);
    PrintScore(report,
               std::string(ModalityName(modality)) + ", leave-one-clip-out (" + std::to_string(n) +
                   " clips), " + buf,
               total);
    report << per_clip.str();
  }
  if (args.forest_trees > 0 || args.boost_rounds > 0) {
    // The forest and the boosting are experiments: their cross-validated
    // report only, no model.
    if (args.forest_trees > 0)
      report << "\nRandom forest (experiment): " << args.forest_trees << " trees, depth "
             << args.forest_depth << ", min samples " << args.forest_min_samples << "\n";
    if (args.boost_rounds > 0)
      report << "\nGradient boosting (experiment): Gentle AdaBoost, one against the rest, "
             << args.boost_rounds << " trees of depth " << args.boost_depth << "\n";
    if (!args.report.empty()) {
      const std::string text = report.str();
      WriteFileAtomically(args.report, [&](std::ostream& out) { out << text; });
    }
    return 0;
  }
  std::vector<const ClipRecord*> everything = all;
  for (const ClipRecord& c : augmented) everything.push_back(&c);
  everything.insert(everything.end(), sim_all.begin(), sim_all.end());
  const auto final_models = TrainModalities(samples(everything), train, dropped);
  for (int mi = 0; mi < kNumModalities; ++mi) {
    model.modality[mi] = final_models[mi];
    model.modality[mi].temperature = temperature[mi];
    model.detector[mi].adaptive_radius = args.adaptive_radius[mi];
    model.detector[mi].point_targets = args.point_targets[mi];
  }
  if (!args.out.empty()) SaveClassifier(model, args.out);
  if (!sim_test.empty()) {
    // Held-out renders scored by the final model (the offline replay equals
    // the online CameraClassifier: halmstad_model_test.cc).
    std::map<std::string, std::array<SimulatedScore, kNumModalities>> by_preset;
    std::array<SimulatedScore, kNumModalities> total;
    for (const SimulatedClip& c : sim_test) {
      const int mi = static_cast<int>(c.record.modality);
      const LogisticModel& m = model.modality[mi];
      const SimulatedScore s = ScoreSimulated(
          c, ReplayClassifications(c.record, ScoreRows(c.record, m), m.temperature, options),
          args.first_frame, options.min_evidence_frames);
      by_preset[c.record.name.substr(0, c.record.name.find("-s"))][mi].Add(s);
      total[mi].Add(s);
    }
    report << "\n## Simulator, held-out renders (";
    for (std::size_t i = 0; i < args.sim_test.size(); ++i)
      report << (i ? ", " : "") << args.sim_test[i].first << " seed " << args.sim_test[i].second;
    report << "), final model\n";
    auto table = [&](const std::string& title, const SimulatedScore& s) {
      if (s.frames == 0) return;
      report << "\n### " << title << "\n\n"
             << "| kind | candidates | drone | bird | aircraft | unknown | of which unsettled | "
                "object-frames seen | detected | called drone |\n"
             << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
      for (int k = 0; k < kNumSimKinds; ++k) {
        const long n = s.calls[k][0] + s.calls[k][1] + s.calls[k][2] + s.calls[k][3];
        if (n == 0 && s.seen[k] == 0) continue;
        report << "| " << SimKindName(k) << " | " << n;
        for (int c = 0; c < 4; ++c) report << " | " << s.calls[k][c];
        report << " | " << s.unsettled[k];
        if (k == kSimNone) {
          report << " | - | - | - |\n";
        } else {
          report << " | " << s.seen[k] << " | " << Fraction(s.detected[k], s.seen[k]) << " | "
                 << Fraction(s.called_drone[k], s.seen[k]) << " |\n";
        }
      }
    };
    for (const auto& [preset, scores] : by_preset) {
      for (int mi = 0; mi < kNumModalities; ++mi)
        table(preset + " (" + ModalityName(static_cast<Modality>(mi)) + " weights)", scores[mi]);
    }
    for (int mi = 0; mi < kNumModalities; ++mi)
      table(std::string("all held-out renders (") + ModalityName(static_cast<Modality>(mi)) +
                " weights)",
            total[mi]);
  }
  if (!args.dev.empty()) {
    // The online path with the model as saved (re-read: what run time loads).
    const ClassifierModel loaded = args.out.empty() ? model : LoadClassifier(args.out);
    for (const char* name : {"V_DRONE_106", "IR_DRONE_145"}) {
      ClipRecord clip;
      Modality m;
      const auto calls =
          ClassifyClip(name, args.dev + "/" + name + ".mp4", args.dev + "/" + name + ".csv", loaded,
                       DetectorOptions{}, options, &clip, &m);  // + the model's detector
      PrintScore(report,
                 std::string(name) + " (held out, online path, modality " + ModalityName(m) + ")",
                 ScoreClip(clip, calls, args.first_frame));
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "done in " << seconds << " s\n";
  std::cout << report.str();
  if (!args.report.empty()) {
    const std::string text = report.str();
    WriteFileAtomically(args.report, [&](std::ostream& out) { out << text; });
  }
  return 0;
}

}  // namespace
}  // namespace skywatch

int main(int argc, char** argv) {
  try {
    return skywatch::Run(skywatch::Parse(argc, argv));
  } catch (const skywatch::InputError& e) {
    std::cerr << "skywatch_train_classifier: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skywatch_train_classifier: " << e.what() << "\n";
    return 1;
  }
}
