// The Detector on the simulator's rendered `swarm` preset (five UAVs 1-3 px
// wide, 15-35 grey levels from the sky, sensor noise sigma 2, clouds), one
// Detector per camera exactly as `skywatch detect` and the pipeline run it,
// scored per camera against the per-camera truth that `simulate` writes to
// gt_2d.csv (the same FrameTruth, rendered in process: the FFV1 videos are
// lossless, so the frames are bit-identical to the videos').
//
// A visible UAV is found when a candidate's centre lies within
// kGatePx + half the candidate's box side of its projection; a candidate
// near no UAV is a false alarm. Frames from kFirstScored on (the model's
// start and the temporal filter's confirmation are excluded).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "engine/detection/detector.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch {
namespace {

constexpr int kFrames = 45;
constexpr int kFirstScored = 8;
constexpr double kGatePx = 6.0;

struct CameraScore {
  long visible = 0, found = 0, candidates = 0, false_alarms = 0;
  double recall() const { return visible ? static_cast<double>(found) / visible : 0.0; }
  double precision() const {
    return candidates ? static_cast<double>(candidates - false_alarms) / candidates : 0.0;
  }
};

bool Near(const Candidate& c, const Eigen::Vector2d& p) {
  const double gate = kGatePx + 0.5 * std::max(c.w, c.h);
  return std::hypot(c.x - p.x(), c.y - p.y()) <= gate;
}

void ScoreFrame(const sim::FrameTruth& truth, std::size_t camera,
                const std::vector<Candidate>& candidates, CameraScore* s) {
  for (const sim::ObjectTruth& u : truth.uavs) {
    const sim::CameraTruth& ct = u.cameras[camera];
    if (!ct.visible) continue;
    ++s->visible;
    if (std::any_of(candidates.begin(), candidates.end(),
                    [&](const Candidate& c) { return Near(c, ct.pixel); }))
      ++s->found;
  }
  for (const Candidate& c : candidates) {
    ++s->candidates;
    const bool on_a_uav = std::any_of(truth.uavs.begin(), truth.uavs.end(), [&](const auto& u) {
      return u.cameras[camera].projects && Near(c, u.cameras[camera].pixel);
    });
    if (!on_a_uav) ++s->false_alarms;
  }
}

// Both configurations on the same rendered frames (rendering dominates).
void RunSwarm(std::uint64_t seed, const std::vector<DetectorOptions>& configs,
              std::vector<std::vector<CameraScore>>* scores) {
  sim::Simulator simulator(sim::PresetScenario("swarm"), seed);
  const std::size_t cameras = simulator.rig().cameras.size();
  std::vector<std::vector<Detector>> detectors;
  for (const DetectorOptions& o : configs) detectors.emplace_back(cameras, Detector(o));
  scores->assign(configs.size(), std::vector<CameraScore>(cameras));
  std::vector<cv::Mat> images;
  for (int f = 0; f < kFrames; ++f) {
    const sim::FrameTruth truth = simulator.Render(&images);
    for (std::size_t k = 0; k < configs.size(); ++k) {
      for (std::size_t c = 0; c < cameras; ++c) {
        const std::vector<Candidate> candidates = detectors[k][c].Process(images[c]);
        if (f >= kFirstScored) ScoreFrame(truth, c, candidates, &(*scores)[k][c]);
      }
    }
  }
}

void Print(const char* name, const std::vector<CameraScore>& scores) {
  for (std::size_t c = 0; c < scores.size(); ++c) {
    const CameraScore& s = scores[c];
    std::cout << name << " cam" << c + 1 << ": recall " << s.recall() << " (" << s.found << "/"
              << s.visible << ") precision " << s.precision() << " (" << s.false_alarms
              << " false of " << s.candidates << ")\n";
  }
}

// The default detector (fixed R = 20) and the per-pixel adaptive radius
// (VibeOptions::adaptive_radius). Measured (seed 1, frames 8-44): fixed
// 0.17-0.39 recall per camera; adaptive 0.77-0.83 (docs/detection.md), with
// no false alarm in either. The issue's target (0.90) is not reached.
TEST(SwarmDetection, AdaptiveRadiusFindsMostSmallFaintUavsWithoutFalseAlarms) {
  DetectorOptions adaptive;
  adaptive.vibe.adaptive_radius = true;
  std::vector<std::vector<CameraScore>> scores;
  RunSwarm(1, {DetectorOptions{}, adaptive}, &scores);
  Print("fixed R", scores[0]);
  Print("adaptive R", scores[1]);
  ASSERT_EQ(scores[1].size(), 4u);
  for (std::size_t c = 0; c < 4; ++c) {
    ASSERT_GT(scores[1][c].visible, 100);
    EXPECT_GE(scores[1][c].recall(), 0.75) << "cam" << c + 1;
    EXPECT_GE(scores[1][c].precision(), 0.95) << "cam" << c + 1;
    EXPECT_GE(scores[1][c].recall(), 1.8 * scores[0][c].recall()) << "cam" << c + 1;
  }
}

}  // namespace
}  // namespace skywatch
