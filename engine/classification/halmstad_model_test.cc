// The committed model (engine/classification/models/halmstad.yml), loaded as
// at run time and run through the online path (the model's Detector for the
// clip's modality + CameraClassifier, default options) on the two shared
// Halmstad dev clips, which are not in its training data: the numbers
// docs/classification.md reports. Skipped when ../shared/data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "engine/classification/classifier.h"
#include "engine/classification/labelled_clips.h"

namespace skywatch {
namespace {

const std::string kDevDir = std::string(SKYWATCH_SHARED_DIR) + "/data/real/detection/halmstad/";
constexpr long kFirstScoredFrame = 30;  // the 31st frame

struct Expected {
  const char* clip;
  Modality modality;
  // docs/classification.md "Held-out dev clips": measured values, asserted
  // as floors a little below them (the goal is 0.95 for both).
  double min_drone_recall;
  double min_drone_precision;
};

void PrintTo(const Expected& e, std::ostream* os) { *os << e.clip; }

class HalmstadDev : public ::testing::TestWithParam<Expected> {};

TEST_P(HalmstadDev, CommittedModelScoresTheDevClipAsDocumented) {
  const Expected e = GetParam();
  const std::string video = kDevDir + e.clip + ".mp4";
  if (!std::filesystem::exists(video)) GTEST_SKIP() << "shared data absent: " << video;
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  ClipRecord clip;
  Modality modality;
  const auto calls = ClassifyClip(e.clip, video, kDevDir + e.clip + ".csv", model,
                                  DetectorOptions{}, ClassifierOptions{}, &clip, &modality);
  EXPECT_EQ(modality, e.modality);
  const ClipScore s = ScoreClip(clip, calls, kFirstScoredFrame);
  const double recall = static_cast<double>(s.called_drone[kModelDrone]) / s.boxes[kModelDrone];
  const double detected = static_cast<double>(s.boxes[kModelDrone] - s.confusion[kModelDrone][4]) /
                          s.boxes[kModelDrone];
  std::cout << e.clip << ": detection recall " << detected << ", drone recall " << recall
            << ", precision of drone calls " << s.DronePrecision() << ", drone calls off objects "
            << s.clutter_calls[0] << "\n";
  EXPECT_GE(detected, 0.95);
  EXPECT_GE(recall, e.min_drone_recall);
  EXPECT_GE(s.DronePrecision(), e.min_drone_precision);
  // Every call is a valid probability, and the tracklet ids are the detector's.
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_GE(calls[i].score, 0.0);
    EXPECT_LE(calls[i].score, 1.0);
    EXPECT_EQ(calls[i].tracklet, clip.rows[i].candidate.tracklet);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Committed, HalmstadDev,
    ::testing::Values(Expected{"V_DRONE_106", Modality::kVisible, 0.93, 0.95},
                      Expected{"IR_DRONE_145", Modality::kThermal, 0.97, 0.95}),
    [](const ::testing::TestParamInfo<Expected>& info) { return std::string(info.param.clip); });

// The training command scores clips offline (RecordClip + ScoreRows +
// ReplayClassifications); the live pipeline runs CameraClassifier. Both must
// give the same calls, or the cross-validated numbers would not describe
// the online classifier.
TEST(CommittedModel, OfflineReplayEqualsTheOnlinePath) {
  const std::string clip_name = "IR_DRONE_145";
  const std::string video = kDevDir + clip_name + ".mp4";
  if (!std::filesystem::exists(video)) GTEST_SKIP() << "shared data absent: " << video;
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  const std::string labels = kDevDir + clip_name + ".csv";
  ClipRecord online;
  const auto calls = ClassifyClip(clip_name, video, labels, model, DetectorOptions{},
                                  ClassifierOptions{}, &online);
  const ClipRecord offline = RecordClip(
      clip_name, video, labels, Modality::kThermal,
      ModelDetectorOptions(model, Modality::kThermal, DetectorOptions{}), model.features);
  const LogisticModel& lm = model.modality[static_cast<int>(Modality::kThermal)];
  const auto replay =
      ReplayClassifications(offline, ScoreRows(offline, lm), lm.temperature, ClassifierOptions{});
  ASSERT_EQ(replay.size(), calls.size());
  ASSERT_GT(calls.size(), 500u);
  int drones = 0;
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(offline.rows[i].candidate.tracklet, online.rows[i].candidate.tracklet);
    EXPECT_EQ(replay[i].target_class, calls[i].target_class) << i;
    EXPECT_DOUBLE_EQ(replay[i].score, calls[i].score) << i;
    drones += calls[i].target_class == TargetClass::kDrone ? 1 : 0;
  }
  EXPECT_GT(drones, 0);
}

TEST(CommittedModel, LoadsAndHasEveryModality) {
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  for (const LogisticModel& m : model.modality) EXPECT_TRUE(m.trained);
  EXPECT_LT(std::filesystem::file_size(DefaultClassifierModelPath()), 1u << 20);
}

}  // namespace
}  // namespace skywatch
