// skywatch_train_classifier: trains the tracklet classifier on labelled clips
// (the Halmstad class clips) and reports its leave-one-clip-out confusion
// per modality (docs/classification.md "Training").
//
//   skywatch_train_classifier --data DIR [--out model.yml] [--report report.md]
//                             [--dev DIR] [--first-frame 30]
//
// DIR holds index.csv (clip,modality,...) and <clip>.mp4 / <clip>.csv. The
// detector runs with its default options (DetectorOptions{}), the features
// and the classifier with theirs. --dev DIR scores V_DRONE_106 and
// IR_DRONE_145 of DIR with the trained model through the online path
// (Detector + CameraClassifier). Deterministic: the same data give a
// byte-identical model. Exit 2 with one line on stderr for bad input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/classification/classifier.h"
#include "engine/classification/labelled_clips.h"
#include "engine/core/atomic_file.h"
#include "engine/core/csv_reader.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

struct Args {
  std::string data, out, report, dev;
  double l2 = TrainOptions{}.l2;
  // Features left out per modality (visible, thermal); the defaults are the
  // documented configuration (docs/classification.md "Decisions").
  std::array<std::vector<std::string>, 2> drop = {std::vector<std::string>{},
                                                  std::vector<std::string>{}};
  int window = FeatureOptions{}.window_frames;
  std::string dump;       // per-row features as CSV (analysis)
  bool sweep = false;     // print a summary per (l2, feature set) and stop
  long first_frame = 30;  // the 31st frame: the detector's start-up is left out
};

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
    } else if (k == "--drop-visible" || k == "--drop-thermal") {
      auto& list = a.drop[k == "--drop-visible" ? 0 : 1];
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
    } else if (k == "--first-frame") {
      a.first_frame = std::stol(value());
    } else if (k == "--help" || k == "-h") {
      std::cout << "skywatch_train_classifier --data DIR [--out model.yml] [--report report.md]"
                   " [--dev DIR] [--first-frame 30]\n";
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
    if (m != "V" && m != "IR") csv.Fail("modality must be V or IR");
    out.push_back({csv.Text("clip"), m == "V" ? Modality::kVisible : Modality::kThermal});
  }
  // Sorted by name: the result does not depend on the index's row order.
  std::sort(out.begin(), out.end(),
            [](const ClipEntry& a, const ClipEntry& b) { return a.name < b.name; });
  return out;
}

using Dropped = std::array<std::vector<int>, 2>;  // feature indices per modality

// The shared weights of features a modality leaves out are zero in its model
// (it was trained with them constant, so this is exactly what it learnt).
void ZeroDropped(const Dropped& dropped, std::vector<LogisticModel>* models) {
  for (int mi = 0; mi < 2; ++mi) {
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

// Class-balanced samples of the given clips, grouped by modality: in each
// modality every class (drone, bird, aircraft, clutter) weighs the same in
// total, and within a class every clip the same.
std::vector<TrainingSample> Samples(const std::vector<const ClipRecord*>& clips, long first_frame,
                                    const Dropped& dropped) {
  std::map<std::pair<int, int>, long> rows_of;  // (clip, class) -> rows
  for (int c = 0; c < static_cast<int>(clips.size()); ++c) {
    for (const CandidateRow& r : clips[c]->rows) {
      if (Sampled(r, first_frame)) ++rows_of[{c, r.label}];
    }
  }
  std::map<std::pair<int, int>, int> clips_of;  // (modality, class) -> clips
  for (const auto& [key, n] : rows_of)
    ++clips_of[{static_cast<int>(clips[key.first]->modality), key.second}];
  // Clutter (candidates on no labelled object) weighs at most what the
  // drones weigh, and less when it is rarer than them: it is a catch-all
  // whose rate is the detector's, not a class of target (thermal: a few dozen
  // rows from two clips would otherwise weigh as much as all the drones).
  std::array<long, 2> drone_rows{}, clutter_rows{};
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
      s.weight = 1.0 / (static_cast<double>(rows_of[{c, r.label}]) * clips_of[{group, r.label}]);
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

struct CrossValidation {
  std::vector<RowLogProbabilities> oof;  // per clip of the list
};

// Leave-one-clip-out over all clips (both modalities pooled: shared
// weights, per-modality standardisation and biases); the temperature per
// modality.
CrossValidation CrossValidate(const std::vector<const ClipRecord*>& all, const TrainOptions& train,
                              const Dropped& dropped, const ClassifierOptions& options,
                              long first_frame, std::array<double, 2>* temperature,
                              std::array<double, 2>* nll) {
  CrossValidation cv;
  cv.oof.resize(all.size());
  for (std::size_t held = 0; held < all.size(); ++held) {
    std::vector<const ClipRecord*> rest;
    for (std::size_t c = 0; c < all.size(); ++c) {
      if (c != held) rest.push_back(all[c]);
    }
    auto fold = TrainLogisticGroups(Samples(rest, first_frame, dropped), 2, train);
    ZeroDropped(dropped, &fold);
    cv.oof[held] = ScoreRows(*all[held], fold[static_cast<int>(all[held]->modality)]);
  }
  // Calibration: per modality the temperature of the settled probabilities
  // that minimises the class-balanced NLL of the out-of-fold outputs.
  for (int mi = 0; mi < 2; ++mi) {
    std::vector<const ClipRecord*> mine;
    std::vector<RowLogProbabilities> lp;
    for (std::size_t c = 0; c < all.size(); ++c) {
      if (static_cast<int>(all[c]->modality) == mi) {
        mine.push_back(all[c]);
        lp.push_back(cv.oof[c]);
      }
    }
    (*nll)[mi] = 1e300;
    (*temperature)[mi] = 1;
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
  const DetectorOptions detector;  // the default detector (docs/classification.md)
  FeatureOptions features;
  features.window_frames = args.window;
  ClassifierOptions options;
  TrainOptions train;
  train.l2 = args.l2;
  Dropped dropped;
  for (int mi = 0; mi < 2; ++mi) {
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
                               args.data + "/" + e.name + ".csv", e.modality, detector, features));
    std::cerr << e.name << ": " << clips.back().frames << " frames, " << clips.back().rows.size()
              << " candidates\n";
  }
  std::vector<const ClipRecord*> all;
  for (const ClipRecord& c : clips) all.push_back(&c);
  if (!args.dump.empty()) {
    WriteFileAtomically(args.dump, [&](std::ostream& out) {
      out << "clip,modality,frame,tracklet,label,x,y,w,h,area,score";
      for (const char* name : FeatureNames()) out << "," << name;
      out << "\n";
      for (const ClipRecord* c : all) {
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
  // Summary of one configuration: per modality the three numbers.
  auto summary = [&](const CrossValidation& cv, const std::array<double, 2>& t,
                     const std::array<double, 2>& nll) {
    std::ostringstream out;
    for (int mi = 0; mi < 2; ++mi) {
      ClipScore total;
      for (std::size_t c = 0; c < all.size(); ++c) {
        if (static_cast<int>(all[c]->modality) != mi) continue;
        total.Add(ScoreClip(*all[c], ReplayClassifications(*all[c], cv.oof[c], t[mi], options),
                            args.first_frame));
      }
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
    std::array<double, 2> temp{}, nll{};
    const CrossValidation cv =
        CrossValidate(all, train, dropped, options, args.first_frame, &temp, &nll);
    for (double p : {0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7}) {
      options.min_class_probability = p;
      std::cout << "min_class_probability " << p << summary(cv, temp, nll) << std::endl;
    }
    return 0;
  }
  std::ostringstream report;
  report << "# Classifier training report\n\nData: " << index.size()
         << " clips; detector DetectorOptions{} (defaults); scored from frame " << args.first_frame
         << " (0-based); leave-one-clip-out over all clips (modalities pooled: shared weights, "
            "per-modality standardisation, biases and temperature).\n";
  ClassifierModel model;
  model.features = features;
  model.description =
      "skywatch_train_classifier on " + std::to_string(index.size()) +
      " Halmstad class clips (index.csv), default detector, leave-one-clip-out calibrated";
  std::array<double, 2> temperature{}, nll{};
  const CrossValidation cv =
      CrossValidate(all, train, dropped, options, args.first_frame, &temperature, &nll);
  std::cerr << "cross-validated:" << summary(cv, temperature, nll) << "\n";
  for (int mi = 0; mi < 2; ++mi) {
    report << "\nFeatures left out of the " << ModalityName(static_cast<Modality>(mi)) << " model:";
    for (const std::string& name : args.drop[mi]) report << " " << name;
    if (args.drop[mi].empty()) report << " none";
    report << ".\n";
  }
  for (int mi = 0; mi < 2; ++mi) {
    const Modality modality = static_cast<Modality>(mi);
    ClipScore total;
    std::ostringstream per_clip;
    per_clip << "\n| clip | boxes | detected | called own class | called drone | drone calls off "
                "objects |\n"
             << "| --- | --- | --- | --- | --- | --- |\n";
    int n = 0;
    for (std::size_t c = 0; c < all.size(); ++c) {
      if (all[c]->modality != modality) continue;
      ++n;
      const auto calls = ReplayClassifications(*all[c], cv.oof[c], temperature[mi], options);
      const ClipScore s = ScoreClip(*all[c], calls, args.first_frame);
      total.Add(s);
      long boxes = 0, detected = 0, own = 0, drone = 0;
      for (int t = 0; t < 3; ++t) {
        boxes += s.boxes[t];
        detected += s.boxes[t] - s.confusion[t][4];
        own += s.confusion[t][t];
        drone += s.called_drone[t];
      }
      per_clip << "| " << all[c]->name << " | " << boxes << " | " << Fraction(detected, boxes)
               << " | " << Fraction(own, boxes) << " | " << Fraction(drone, boxes) << " | "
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
  auto final_models = TrainLogisticGroups(Samples(all, args.first_frame, dropped), 2, train);
  ZeroDropped(dropped, &final_models);
  for (int mi = 0; mi < 2; ++mi) {
    model.modality[mi] = final_models[mi];
    model.modality[mi].temperature = temperature[mi];
  }
  if (!args.out.empty()) SaveClassifier(model, args.out);
  if (!args.dev.empty()) {
    // The online path with the model as saved (re-read: what run time loads).
    const ClassifierModel loaded = args.out.empty() ? model : LoadClassifier(args.out);
    for (const char* name : {"V_DRONE_106", "IR_DRONE_145"}) {
      ClipRecord clip;
      Modality m;
      const auto calls =
          ClassifyClip(name, args.dev + "/" + name + ".mp4", args.dev + "/" + name + ".csv", loaded,
                       detector, options, &clip, &m);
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
