#include "engine/classification/classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

std::string TempPath(const std::string& name) {
  const std::string dir = std::string(SKYWATCH_TEST_TMP) + "/classification";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

// Samples from a known logistic model in two features: P(class k | x) is
// softmax(a_k . x + b_k), so the fitted model's probabilities must match the
// empirical class frequencies (calibration) on fresh samples.
ClassProbabilities TrueProbabilities(double x0, double x1) {
  const double z[kNumModelClasses] = {1.5 * x0, -1.0 * x0 + 0.8 * x1, -1.2 * x1, 0.3};
  double m = -1e9, s = 0;
  for (double v : z) m = std::max(m, v);
  ClassProbabilities p{};
  for (int k = 0; k < kNumModelClasses; ++k) s += (p[k] = std::exp(z[k] - m));
  for (double& v : p) v /= s;
  return p;
}

std::vector<TrainingSample> Draw(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TrainingSample> out;
  for (int i = 0; i < n; ++i) {
    TrainingSample s;
    s.x.fill(0.0);
    s.x[0] = g(rng);
    s.x[1] = g(rng);
    s.x[2] = g(rng);  // irrelevant
    const ClassProbabilities p = TrueProbabilities(s.x[0], s.x[1]);
    double r = u(rng), c = 0;
    s.label = kNumModelClasses - 1;
    for (int k = 0; k < kNumModelClasses; ++k) {
      c += p[k];
      if (r < c) {
        s.label = k;
        break;
      }
    }
    out.push_back(s);
  }
  return out;
}

TEST(TrainLogistic, IsDeterministicAndCalibrated) {
  const auto train = Draw(4000, 1);
  TrainOptions options;
  options.l2 = 1e-4;
  const LogisticModel a = TrainLogistic(train, options);
  const LogisticModel b = TrainLogistic(train, options);
  for (int k = 0; k < kNumModelClasses; ++k) {
    for (int d = 0; d <= kNumFeatures; ++d) EXPECT_EQ(a.weights[k][d], b.weights[k][d]);
  }
  // Reliability on fresh samples: in bins of predicted drone probability the
  // observed drone frequency agrees within 0.06.
  const auto test = Draw(8000, 2);
  std::array<double, 5> sum_p{}, hits{}, count{};
  double truth_gap = 0;
  for (const TrainingSample& s : test) {
    const ClassProbabilities lp = a.LogProbabilities(s.x);
    const double p = std::exp(lp[kModelDrone]);
    const int bin = std::min(4, static_cast<int>(p * 5));
    sum_p[bin] += p;
    hits[bin] += s.label == kModelDrone ? 1 : 0;
    count[bin] += 1;
    truth_gap += std::abs(p - TrueProbabilities(s.x[0], s.x[1])[kModelDrone]) / test.size();
  }
  for (int bin = 0; bin < 5; ++bin) {
    if (count[bin] < 200) continue;
    EXPECT_NEAR(hits[bin] / count[bin], sum_p[bin] / count[bin], 0.06) << bin;
  }
  // And close to the true model's probability on average.
  EXPECT_LT(truth_gap, 0.03);
}

TEST(TrainLogisticGroups, SharesWeightsButStandardisesAndBiasesEachGroup) {
  // Group 1 is group 0's data with feature 0 scaled by 3 and shifted by 10
  // (another sensor): per-group standardisation makes them the same problem,
  // so both groups' models give the same probabilities on matching inputs.
  std::vector<TrainingSample> samples = Draw(3000, 7);
  const std::size_t n = samples.size();
  for (std::size_t i = 0; i < n; ++i) {
    TrainingSample s = samples[i];
    s.x[0] = 3 * s.x[0] + 10;
    s.group = 1;
    samples.push_back(s);
  }
  const auto models = TrainLogisticGroups(samples, 2, TrainOptions{});
  ASSERT_EQ(models.size(), 2u);
  for (int k = 0; k < kNumModelClasses; ++k) {
    for (int d = 1; d <= kNumFeatures; ++d)
      EXPECT_EQ(models[0].weights[k][d], models[1].weights[k][d]);
  }
  EXPECT_NEAR(models[1].mean[0], 3 * models[0].mean[0] + 10, 1e-9);
  FeatureVector a{}, b{};
  a[0] = 0.7;
  a[1] = -0.4;
  b = a;
  b[0] = 3 * a[0] + 10;
  const ClassProbabilities pa = models[0].LogProbabilities(a), pb = models[1].LogProbabilities(b);
  for (int k = 0; k < kNumModelClasses; ++k) EXPECT_NEAR(pa[k], pb[k], 1e-6);
  // A group without samples is refused.
  std::vector<TrainingSample> only0(samples.begin(), samples.begin() + static_cast<long>(n));
  EXPECT_THROW(TrainLogisticGroups(only0, 2, TrainOptions{}), std::invalid_argument);
}

TEST(TrainLogistic, RejectsEmptyInput) {
  EXPECT_THROW(TrainLogistic({}, TrainOptions{}), std::invalid_argument);
}

TEST(TrackletEvidence, SettlesOnTheMeanLogProbabilityAndIsUniformWithout) {
  TrackletEvidence e;
  const ClassProbabilities none = e.Probabilities(1.0);
  for (double p : none) EXPECT_DOUBLE_EQ(p, 0.25);
  const ClassProbabilities lp = {std::log(0.7), std::log(0.1), std::log(0.1), std::log(0.1)};
  const ClassProbabilities other = {std::log(0.1), std::log(0.7), std::log(0.1), std::log(0.1)};
  // One contrary frame among many moves the settled value only a little.
  e.Add(other);
  for (int i = 0; i < 29; ++i) e.Add(lp);
  const ClassProbabilities p = e.Probabilities(1.0);
  EXPECT_GT(p[kModelDrone], 0.6);
  EXPECT_LT(p[kModelBird], 0.15);
  // A higher temperature flattens.
  EXPECT_LT(e.Probabilities(2.0)[kModelDrone], p[kModelDrone]);
  double s = 0;
  for (double v : p) s += v;
  EXPECT_NEAR(s, 1.0, 1e-12);
}

TEST(Decide, UnknownWithShortOrWeakEvidence) {
  ClassifierOptions o;
  const ClassProbabilities strong = {0.9, 0.05, 0.03, 0.02};
  Classification c = Decide(strong, o.min_evidence_frames, o);
  EXPECT_EQ(c.target_class, TargetClass::kDrone);
  EXPECT_DOUBLE_EQ(c.score, 0.9);
  c = Decide(strong, o.min_evidence_frames - 1, o);
  EXPECT_EQ(c.target_class, TargetClass::kUnknown);
  EXPECT_NEAR(c.score, 0.1, 1e-12);
  const ClassProbabilities weak = {0.4, 0.3, 0.2, 0.1};
  EXPECT_EQ(Decide(weak, 100, o).target_class, TargetClass::kUnknown);
  const ClassProbabilities clutter = {0.1, 0.1, 0.1, 0.7};
  c = Decide(clutter, 100, o);
  EXPECT_EQ(c.target_class, TargetClass::kUnknown);
  EXPECT_NEAR(c.score, 0.9, 1e-12);
  EXPECT_STREQ(TargetClassName(Decide({0.1, 0.1, 0.75, 0.05}, 100, o).target_class), "aircraft");
}

ClassifierModel SmallModel() {
  ClassifierModel m;
  m.description = "test";
  for (int mi = 0; mi < kNumModalities; ++mi) {
    m.modality[mi] = TrainLogistic(Draw(500, 3 + mi), TrainOptions{});
    m.modality[mi].temperature = 1.5 + mi;
  }
  m.detector[static_cast<int>(Modality::kMonoVisible)].adaptive_radius = true;
  return m;
}

TEST(ModelFile, SaveLoadSaveIsByteIdentical) {
  const std::string a = TempPath("model_a.yml"), b = TempPath("model_b.yml");
  const ClassifierModel m = SmallModel();
  SaveClassifier(m, a);
  const ClassifierModel loaded = LoadClassifier(a);
  SaveClassifier(loaded, b);
  EXPECT_EQ(ReadWholeFile(a), ReadWholeFile(b));
  for (int mi = 0; mi < kNumModalities; ++mi) {
    EXPECT_EQ(loaded.detector[mi].adaptive_radius, m.detector[mi].adaptive_radius);
    EXPECT_TRUE(loaded.modality[mi].trained);
    EXPECT_EQ(loaded.modality[mi].temperature, m.modality[mi].temperature);
    for (int k = 0; k < kNumModelClasses; ++k) {
      for (int d = 0; d <= kNumFeatures; ++d) {
        EXPECT_EQ(loaded.modality[mi].weights[k][d], m.modality[mi].weights[k][d]);
      }
    }
  }
  EXPECT_EQ(loaded.features.window_frames, m.features.window_frames);
}

// A model of the first format (visible and thermal groups, no detector
// settings) still loads: its mono-visible group is untrained, its detectors
// the defaults, and a mono-visible camera calls nothing.
TEST(ModelFile, FirstFormatLoadsWithoutAMonoVisibleGroup) {
  const std::string now = TempPath("model_v2.yml"), old = TempPath("model_v1.yml");
  SaveClassifier(SmallModel(), now);
  std::string text = ReadWholeFile(now);
  text.replace(text.find("skywatch-classifier-2"), 21, "skywatch-classifier-1");
  text = text.substr(0, text.find("mono-visible:"));
  for (std::size_t at; (at = text.find("   detector_adaptive_radius: ")) != std::string::npos;)
    text.erase(at, text.find('\n', at) - at + 1);
  WriteFileAtomically(old, [&](std::ostream& out) { out << text; });
  const ClassifierModel loaded = LoadClassifier(old);
  EXPECT_TRUE(loaded.modality[static_cast<int>(Modality::kVisible)].trained);
  EXPECT_TRUE(loaded.modality[static_cast<int>(Modality::kThermal)].trained);
  EXPECT_FALSE(loaded.modality[static_cast<int>(Modality::kMonoVisible)].trained);
  for (const ModalityDetector& d : loaded.detector) EXPECT_FALSE(d.adaptive_radius);
  // The second format needs its detector settings.
  std::string missing = ReadWholeFile(now);
  const std::size_t at = missing.find("   detector_adaptive_radius: ");
  missing.erase(at, missing.find('\n', at) - at + 1);
  const std::string cut = TempPath("model_no_detector.yml");
  WriteFileAtomically(cut, [&](std::ostream& out) { out << missing; });
  try {
    LoadClassifier(cut);
    FAIL() << "no error without detector_adaptive_radius";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("detector_adaptive_radius"), std::string::npos)
        << e.what();
  }
}

// The point targets (docs/detection.md "Point targets") are a detector
// setting a model may carry per modality: written only when on (a model
// without them is the same file as before), read back, and handed to the
// run time's detector by ModelDetectorOptions; a bad value names the key.
TEST(ModelFile, PointTargetsAreAnOptionalDetectorSetting) {
  ClassifierModel m = SmallModel();
  const std::string without = TempPath("model_no_points.yml");
  SaveClassifier(m, without);
  EXPECT_EQ(ReadWholeFile(without).find("detector_point_targets"), std::string::npos);
  for (const ModalityDetector& d : LoadClassifier(without).detector) EXPECT_FALSE(d.point_targets);

  const int mono = static_cast<int>(Modality::kMonoVisible);
  m.detector[mono].point_targets = true;
  const std::string with = TempPath("model_points.yml"), again = TempPath("model_points_2.yml");
  SaveClassifier(m, with);
  const ClassifierModel loaded = LoadClassifier(with);
  for (int mi = 0; mi < kNumModalities; ++mi)
    EXPECT_EQ(loaded.detector[mi].point_targets, mi == mono);
  SaveClassifier(loaded, again);
  EXPECT_EQ(ReadWholeFile(with), ReadWholeFile(again));
  EXPECT_TRUE(ModelDetectorOptions(loaded, Modality::kMonoVisible, {}).point_targets.enabled);
  EXPECT_FALSE(ModelDetectorOptions(loaded, Modality::kVisible, {}).point_targets.enabled);

  std::string text = ReadWholeFile(with);
  const std::string key = "detector_point_targets: 1";
  text.replace(text.find(key), key.size(), "detector_point_targets: 2");
  const std::string bad = TempPath("model_points_bad.yml");
  WriteFileAtomically(bad, [&](std::ostream& out) { out << text; });
  try {
    LoadClassifier(bad);
    FAIL() << "no error for detector_point_targets: 2";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("detector_point_targets"), std::string::npos) << e.what();
  }
}

TEST(Modality, NamesParseStrictly) {
  for (int m = 0; m < kNumModalities; ++m) {
    Modality back;
    ASSERT_TRUE(ParseModality(ModalityName(static_cast<Modality>(m)), &back));
    EXPECT_EQ(static_cast<int>(back), m);
  }
  using Choice = ClassifierOptions::ModalityChoice;
  for (Choice c : {Choice::kAuto, Choice::kVisible, Choice::kThermal, Choice::kMonoVisible}) {
    Choice back = Choice::kAuto;
    ASSERT_TRUE(ParseModalityChoice(ModalityChoiceName(c), &back));
    EXPECT_EQ(back, c);
  }
  EXPECT_STREQ(ModalityChoiceName(Choice::kMonoVisible), "mono-visible");
  Choice c = Choice::kVisible;
  for (const char* bad : {"", "Visible", "mono", "ir", "auto ", "mono_visible"}) {
    EXPECT_FALSE(ParseModalityChoice(bad, &c)) << bad;
  }
  EXPECT_EQ(c, Choice::kVisible);  // untouched
  Modality m;
  EXPECT_FALSE(ParseModality("auto", &m));  // a model group, not a choice
}

TEST(Modality, ResolvedFromTheChoiceOrTheFirstFrame) {
  using Choice = ClassifierOptions::ModalityChoice;
  const cv::Mat grey(32, 32, CV_8UC3, cv::Scalar(90, 90, 90));
  const cv::Mat sky(32, 32, CV_8UC3, cv::Scalar(200, 150, 100));
  EXPECT_EQ(ResolveModality(Choice::kAuto, grey), Modality::kThermal);
  EXPECT_EQ(ResolveModality(Choice::kAuto, sky), Modality::kVisible);
  EXPECT_EQ(ResolveModality(Choice::kMonoVisible, grey), Modality::kMonoVisible);
  EXPECT_EQ(ResolveModality(Choice::kThermal, sky), Modality::kThermal);
  EXPECT_EQ(ResolveModality(Choice::kVisible, grey), Modality::kVisible);
  ClassifierModel model;
  model.detector[static_cast<int>(Modality::kMonoVisible)].adaptive_radius = true;
  EXPECT_TRUE(
      ModelDetectorOptions(model, Modality::kMonoVisible, DetectorOptions{}).vibe.adaptive_radius);
  EXPECT_FALSE(
      ModelDetectorOptions(model, Modality::kThermal, DetectorOptions{}).vibe.adaptive_radius);
  DetectorOptions on;
  on.vibe.adaptive_radius = true;  // an explicit on stays on
  EXPECT_TRUE(ModelDetectorOptions(model, Modality::kThermal, on).vibe.adaptive_radius);
}

void ExpectInputErrorNaming(const std::string& path) {
  try {
    LoadClassifier(path);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(ModelFile, MissingOrCorruptIsAnInputErrorNamingTheFile) {
  ExpectInputErrorNaming(TempPath("does_not_exist.yml"));
  const std::string garbage = TempPath("garbage.yml");
  WriteFileAtomically(garbage, [](std::ostream& out) { out << "{{{ not yaml ::: [\n\x01\x02"; });
  ExpectInputErrorNaming(garbage);
  const std::string empty = TempPath("empty.yml");
  WriteFileAtomically(empty, [](std::ostream&) {});
  ExpectInputErrorNaming(empty);
  // A real model cut in half.
  const std::string full = TempPath("full.yml"), cut = TempPath("cut.yml");
  SaveClassifier(SmallModel(), full);
  const std::string text = ReadWholeFile(full);
  WriteFileAtomically(cut, [&](std::ostream& out) { out << text.substr(0, text.size() / 2); });
  ExpectInputErrorNaming(cut);
  // Another YAML file.
  const std::string other = TempPath("other.yml");
  WriteFileAtomically(other,
                      [](std::ostream& out) { out << "%YAML:1.0\n---\nformat: something-else\n"; });
  ExpectInputErrorNaming(other);
}

TEST(FrameHasColour, GreyStoredAsBgrIsNotColour) {
  cv::Mat grey(64, 64, CV_8UC3, cv::Scalar(90, 90, 90));
  EXPECT_FALSE(FrameHasColour(grey));
  cv::Mat sky(64, 64, CV_8UC3, cv::Scalar(200, 150, 100));
  EXPECT_TRUE(FrameHasColour(sky));
  EXPECT_FALSE(FrameHasColour(cv::Mat(64, 64, CV_8UC1, cv::Scalar(3))));
}

TEST(CameraClassifier, SameInputSameOutputAndUnknownUntilEvidence) {
  const ClassifierModel m = SmallModel();
  ClassifierOptions o;
  o.modality = ClassifierOptions::ModalityChoice::kThermal;
  CameraClassifier a(m, o), b(m, o);
  cv::Mat frame(100, 100, CV_8UC1, cv::Scalar(30));
  for (int f = 0; f < 40; ++f) {
    Candidate c;
    c.x = 20 + f;
    c.y = 50;
    c.w = c.h = 5;
    c.area = 15;
    c.score = 8;
    c.tracklet = 3;
    cv::circle(frame, cv::Point(static_cast<int>(c.x), 50), 2, cv::Scalar(200), -1);
    const auto ra = a.Process(frame, {c});
    const auto rb = b.Process(frame, {c});
    ASSERT_EQ(ra.size(), 1u);
    EXPECT_EQ(ra[0].tracklet, 3);
    EXPECT_EQ(ra[0].target_class, rb[0].target_class);
    EXPECT_EQ(ra[0].score, rb[0].score);
    // Features from min_observations, a named class only after
    // min_evidence_frames frames with features.
    const int with_features = std::max(0, f + 2 - m.features.min_observations);
    EXPECT_EQ(ra[0].evidence_frames, with_features);
    if (with_features < o.min_evidence_frames) {
      EXPECT_EQ(ra[0].target_class, TargetClass::kUnknown);
    }
    frame.setTo(cv::Scalar(30));
  }
  EXPECT_EQ(a.modality(), Modality::kThermal);
  // Each modality scores with its own group: the same track, different
  // probabilities; an untrained group calls nothing.
  ClassifierModel untrained = m;
  untrained.modality[static_cast<int>(Modality::kMonoVisible)].trained = false;
  std::array<ClassProbabilities, kNumModalities> last{};
  for (int mi = 0; mi < kNumModalities; ++mi) {
    ClassifierOptions om;
    om.modality = static_cast<ClassifierOptions::ModalityChoice>(mi + 1);
    CameraClassifier c(m, om), u(untrained, om);
    for (int f = 0; f < 30; ++f) {
      Candidate cand;
      cand.x = 20 + f;
      cand.y = 50;
      cand.w = cand.h = 5;
      cand.area = 15;
      cand.score = 8;
      cand.tracklet = 1;
      cv::circle(frame, cv::Point(static_cast<int>(cand.x), 50), 2, cv::Scalar(200), -1);
      last[mi] = c.Process(frame, {cand})[0].probabilities;
      const Classification k = u.Process(frame, {cand})[0];
      if (mi == static_cast<int>(Modality::kMonoVisible)) {
        EXPECT_EQ(k.evidence_frames, 0);
        EXPECT_EQ(k.target_class, TargetClass::kUnknown);
      }
      frame.setTo(cv::Scalar(30));
    }
    EXPECT_EQ(c.modality(), static_cast<Modality>(mi));
  }
  EXPECT_NE(last[0], last[1]);
  EXPECT_NE(last[1], last[2]);
}

}  // namespace
}  // namespace skywatch
