// Simulator renders as labelled clips (simulated_clips.h): every camera a
// clip, candidates labelled from the frame's truth, insects scored as their
// own kind.
#include "engine/classification/simulated_clips.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch {
namespace {

constexpr long kFrames = 40;

// One render shared by the tests (building a renderer costs seconds).
const std::vector<SimulatedClip>& Mixed() {
  static const std::vector<SimulatedClip> clips = [] {
    SimulationOptions options;
    options.max_frames = kFrames;
    return RecordSimulation("mixed", 1, DetectorOptions{}, FeatureOptions{}, options);
  }();
  return clips;
}

TEST(SimulatedClips, EveryCameraIsAClipLabelledFromTheTruth) {
  const std::vector<SimulatedClip>& clips = Mixed();
  sim::Simulator simulator(sim::PresetScenario("mixed"), 1);
  ASSERT_EQ(clips.size(), simulator.rig().cameras.size());
  std::vector<sim::FrameTruth> truth;
  for (long f = 0; f < kFrames; ++f) truth.push_back(simulator.Skip());
  long drone_rows = 0;
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const ClipRecord& r = clips[c].record;
    EXPECT_EQ(r.name, "mixed-s1-" + simulator.rig().cameras[c].id);
    EXPECT_EQ(r.frames, kFrames);
    EXPECT_EQ(r.modality, Modality::kMonoVisible);  // a mono render of visible-light cameras
    for (const CandidateRow& row : r.rows) {
      if (row.label != kModelDrone) continue;
      ++drone_rows;
      // Within the gate of some UAV's truth pixel in this camera.
      double best = 1e9;
      for (const sim::ObjectTruth& u : truth[row.frame].uavs) {
        if (!u.cameras[c].visible) continue;
        best = std::min(best, std::hypot(row.candidate.x - u.cameras[c].pixel.x(),
                                         row.candidate.y - u.cameras[c].pixel.y()));
      }
      EXPECT_LE(best, SimulationOptions{}.gate_px * std::sqrt(2.0) + 1e-9) << r.name;
    }
    // One box per visible drone, bird and aircraft of each frame.
    for (long f = 0; f < kFrames; ++f) {
      std::size_t seen = 0;
      for (const auto* list : {&truth[f].uavs, &truth[f].birds, &truth[f].aircraft}) {
        for (const sim::ObjectTruth& o : *list) seen += o.cameras[c].visible ? 1 : 0;
      }
      const auto b = r.boxes.find(f);
      EXPECT_EQ(b == r.boxes.end() ? 0 : b->second.size(), seen) << r.name << " frame " << f;
    }
  }
  EXPECT_GT(drone_rows, 50);  // the default detector finds the mixed preset's drones
}

TEST(SimulatedClips, InsectsBelongToTheirOwnCameraOnly) {
  const std::vector<SimulatedClip>& clips = Mixed();
  const sim::Scenario scenario = sim::PresetScenario("mixed");
  ASSERT_EQ(scenario.insects.size(), 1u);
  for (std::size_t c = 0; c < clips.size(); ++c) {
    const bool own = static_cast<int>(c) == scenario.insects[0].camera_index;
    EXPECT_EQ(!clips[c].insects.empty(), own) << clips[c].record.name;
  }
}

TEST(SimulatedClips, ScoreCountsCallsPerKind) {
  const std::vector<SimulatedClip>& clips = Mixed();
  for (const SimulatedClip& clip : clips) {
    const std::size_t n = clip.record.rows.size();
    std::vector<Classification> drone(n), unknown(n);
    for (auto& c : drone) {
      c.target_class = TargetClass::kDrone;
      c.evidence_frames = 10;
    }
    const SimulatedScore d = ScoreSimulated(clip, drone, 0, 10);
    const SimulatedScore u = ScoreSimulated(clip, unknown, 0, 10);
    EXPECT_EQ(d.frames, kFrames);
    long rows = 0;
    for (int k = 0; k < kNumSimKinds; ++k) {
      rows += u.calls[k][static_cast<int>(TargetClass::kUnknown)];
      EXPECT_EQ(u.called_drone[k], 0);
      EXPECT_EQ(d.unsettled[k], 0);  // 10 evidence frames each
      EXPECT_EQ(u.unsettled[k], u.calls[k][static_cast<int>(TargetClass::kUnknown)]);
      EXPECT_EQ(d.called_drone[k], d.detected[k]);  // every detected object has a drone call
      EXPECT_LE(d.detected[k], d.seen[k]);
      EXPECT_EQ(d.calls[k][static_cast<int>(TargetClass::kDrone)],
                u.calls[k][static_cast<int>(TargetClass::kUnknown)]);
    }
    EXPECT_EQ(rows, static_cast<long>(n));
    // Rows labelled drone in the record are the drone kind's candidates.
    long drone_rows = 0;
    for (const CandidateRow& r : clip.record.rows) drone_rows += r.label == kModelDrone ? 1 : 0;
    EXPECT_EQ(u.calls[kSimDrone][static_cast<int>(TargetClass::kUnknown)], drone_rows);
  }
}

TEST(SimulatedClips, AColourRenderTrainsTheVisibleWeights) {
  SimulationOptions options;
  options.max_frames = 1;
  const auto clips = RecordSimulation("weather", 1, DetectorOptions{}, FeatureOptions{}, options);
  ASSERT_FALSE(clips.empty());
  for (const SimulatedClip& c : clips) EXPECT_EQ(c.record.modality, Modality::kVisible);
}

// The committed model on a render it was not trained on (mixed seed 4 is
// held out by deploy/train-classifier.sh): docs/classification.md
// "Simulator", measured on the first 120 frames; floors a little below.
TEST(SimulatedClips, CommittedModelCallsHeldOutSimulatedDronesDroneAndBirdsNot) {
  const ClassifierModel model = LoadClassifier(DefaultClassifierModelPath());
  SimulationOptions options;
  options.max_frames = 120;
  SimulatedScore total;
  DetectorsByModality detectors;  // what the run time detects each modality with
  for (int mi = 0; mi < kNumModalities; ++mi)
    detectors[mi] = ModelDetectorOptions(model, static_cast<Modality>(mi), DetectorOptions{});
  for (const SimulatedClip& c : RecordSimulation("mixed", 4, detectors, model.features, options)) {
    const LogisticModel& m = model.modality[static_cast<int>(c.record.modality)];
    total.Add(ScoreSimulated(
        c, ReplayClassifications(c.record, ScoreRows(c.record, m), m.temperature, {}), 30,
        ClassifierOptions{}.min_evidence_frames));
  }
  auto share = [&](int kind, TargetClass call) {
    const auto& k = total.calls[kind];
    return static_cast<double>(k[static_cast<int>(call)]) / (k[0] + k[1] + k[2] + k[3]);
  };
  const double drone = share(kSimDrone, TargetClass::kDrone);
  const double bird = share(kSimBird, TargetClass::kDrone);
  std::cout << "mixed seed 4: drone candidates called drone " << drone << ", bird candidates "
            << bird << "\n";
  // Measured 0.939 and 0.027 with the mono-visible group and its detector
  // (the adaptive radius); 0.423 and 0.000 with the renders in the thermal
  // group and the fixed radius before, 0.000 and 0.000 with the
  // Halmstad-only model (its drones were called bird). Per track-frame
  // after the tracker's fusion the birds are 0.000 drone on this render
  // (docs/classification.md "Simulator, held-out renders").
  EXPECT_GE(drone, 0.90);
  EXPECT_LE(bird, 0.04);
}

}  // namespace
}  // namespace skywatch
