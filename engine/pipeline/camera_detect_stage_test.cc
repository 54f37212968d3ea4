// CameraDetectStage::background_start (issue 24): the first frame's model
// initialisation runs beside the stream; afterwards the stage gives exactly
// the rows of a stage that saw the same frames without the skipped ones.
#include "engine/pipeline/camera_detect_stage.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch {
namespace {

std::vector<cv::Mat> SwarmFrames(int n) {
  sim::Simulator simulator(sim::PresetScenario("swarm"), 1);
  std::vector<cv::Mat> out, images;
  for (int i = 0; i < n; ++i) {
    simulator.Render(&images);
    out.push_back(images.at(0).clone());
  }
  return out;
}

TEST(CameraDetectStage, BackgroundStartSkipsOnlyTheFramesOfTheStart) {
  const std::vector<cv::Mat> frames = SwarmFrames(60);
  CameraDetectStageOptions options;
  options.background_start = true;
  CameraDetectStage live("cam1", options);
  std::vector<std::vector<Observation2d>> live_rows;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    // A 50 Hz camera: the start (some 50 ms of CPU) takes a few frames.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    live_rows.push_back(live.Process(frames[i], i, i / 30.0));
  }
  const long skipped = live.frames_skipped_at_start();
  // Frame 0 started the model, the frames that came while it ran are
  // skipped (the next one at least: it came 20 ms later); up to 1 s of a
  // loaded machine leaves 10 frames to compare.
  ASSERT_GE(skipped, 1);
  ASSERT_LT(skipped, 50);
  options.background_start = false;
  CameraDetectStage offline("cam1", options);
  std::vector<Observation2d> expected = offline.Process(frames[0], 0, 0.0);
  EXPECT_TRUE(expected.empty());
  long compared_rows = 0;
  for (int i = 1; i < static_cast<int>(frames.size()); ++i) {
    if (i <= skipped) {
      EXPECT_TRUE(live_rows[i].empty()) << "frame " << i;
      continue;
    }
    const std::vector<Observation2d> rows = offline.Process(frames[i], i, i / 30.0);
    ASSERT_EQ(rows.size(), live_rows[i].size()) << "frame " << i;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      EXPECT_EQ(rows[k].x, live_rows[i][k].x);
      EXPECT_EQ(rows[k].y, live_rows[i][k].y);
      EXPECT_EQ(rows[k].score, live_rows[i][k].score);
      ++compared_rows;
    }
  }
  // The swarm's UAVs are detected once the stage runs.
  EXPECT_GT(compared_rows, 5);
  EXPECT_EQ(offline.frames_skipped_at_start(), 0);
}

}  // namespace
}  // namespace skywatch
