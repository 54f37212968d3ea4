// CameraDetectStage::background_start (issue 24): the first frame's model
// initialisation runs beside the stream, below its priority; frames offered
// meanwhile are refused (no rows); afterwards the stage gives exactly the
// rows of a synchronous stage.
#include "engine/pipeline/camera_detect_stage.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <string>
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

// The highest nice value among this process's threads now.
int HighestThreadNice() {
  int highest = -21;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    errno = 0;
    const int nice =
        getpriority(PRIO_PROCESS, static_cast<id_t>(std::stoul(task.path().filename())));
    if (errno == 0) highest = std::max(highest, nice);
  }
  return highest;
}

TEST(CameraDetectStage, BackgroundStartRunsBelowTheStreamsPriority) {
  const std::vector<cv::Mat> frames = SwarmFrames(2);
  errno = 0;
  const int base = getpriority(PRIO_PROCESS, 0);
  ASSERT_EQ(errno, 0);
  if (base > 19 - kBackgroundStartNiceIncrement) GTEST_SKIP() << "already at nice " << base;
  CameraDetectStageOptions options;
  options.background_start = true;
  CameraDetectStage live("cam1", options);
  ASSERT_TRUE(live.Process(frames[0], 0, 0.0).empty());  // starts the model
  // The start's thread lowers its priority first thing and then works for
  // tens of milliseconds (longer at the lower priority on a busy machine).
  bool seen = false;
  for (int i = 0; i < 20000 && !seen; ++i) {
    seen = HighestThreadNice() == base + kBackgroundStartNiceIncrement;
    if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(seen) << "no thread at nice " << base + kBackgroundStartNiceIncrement;
}

TEST(CameraDetectStage, BackgroundStartSkipsOnlyTheFramesOfTheStart) {
  const std::vector<cv::Mat> frames = SwarmFrames(40);
  CameraDetectStageOptions options;
  options.background_start = true;
  CameraDetectStage live("cam1", options);
  EXPECT_TRUE(live.Process(frames[0], 0, 0.0).empty());  // starts the model
  // A 50 Hz camera offers frame 1 until the stage takes it: every refusal
  // (the start is still running) is a skipped frame without rows. At least
  // the first is refused: the start takes some 50 ms of CPU.
  std::vector<Observation2d> first;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const long before = live.frames_skipped_at_start();
    first = live.Process(frames[1], 1, 1 / 30.0);
    if (live.frames_skipped_at_start() == before) break;
    ASSERT_TRUE(first.empty());
    ASSERT_LT(before, 3000) << "the start did not end within a minute";
  }
  EXPECT_GE(live.frames_skipped_at_start(), 1);
  std::vector<std::vector<Observation2d>> live_rows = {{}, first};
  for (int i = 2; i < static_cast<int>(frames.size()); ++i)
    live_rows.push_back(live.Process(frames[i], i, i / 30.0));
  // The same frames in order, synchronously: the same rows from frame 1 on.
  options.background_start = false;
  CameraDetectStage offline("cam1", options);
  EXPECT_TRUE(offline.Process(frames[0], 0, 0.0).empty());
  long compared_rows = 0;
  for (int i = 1; i < static_cast<int>(frames.size()); ++i) {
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
  EXPECT_GT(compared_rows, 20);
  EXPECT_EQ(offline.frames_skipped_at_start(), 0);
}

}  // namespace
}  // namespace skywatch
