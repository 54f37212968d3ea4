// The simulator as live cameras (simulated_cameras.h): the frame-set cache
// they share, and SimulatedVideo's frames against the simulator's own
// renders.
#include "engine/pipeline/simulated_cameras.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "engine/pipeline/frame_set_cache.h"
#include "engine/sim/presets.h"

namespace skywatch {
namespace {

TEST(FrameSetCache, EachCameraTakesItsPartOnceAndOldSetsGo) {
  FrameSetCache<int> sets(3, 4);
  sets.Add(0, {10, 11, 12});
  sets.Add(1, {20, 21});  // camera 2's part missing: nothing to take
  EXPECT_EQ(sets.Take(0, 1), 11);
  EXPECT_EQ(sets.Take(0, 1), std::nullopt);  // taken
  EXPECT_EQ(sets.Take(0, 0), 10);
  EXPECT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets.Take(0, 2), 12);  // the last part: the set goes
  EXPECT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets.Take(1, 2), std::nullopt);
  EXPECT_EQ(sets.Take(1, 3), std::nullopt);  // no such camera
  EXPECT_EQ(sets.Take(7, 0), std::nullopt);  // never added
  // Asking for set 6 forgets every set older than 6 - 4.
  sets.Add(6, {60, 61, 62});
  EXPECT_EQ(sets.Take(6, 0), 60);
  EXPECT_EQ(sets.Take(1, 0), std::nullopt);
  EXPECT_EQ(sets.size(), 1u);
}

// Frame k of every camera is the simulator's render k, whichever camera asks
// first and in whatever order; a camera that fell behind the kept sets gets
// its newest frame again.
TEST(SimulatedVideo, FramesAreTheSimulatorsRendersInAnyOrder) {
  sim::Scenario scenario = sim::PresetScenario("crossing");
  SimulatedVideo video(scenario, 5);
  auto sources = video.Sources(0, 24);
  ASSERT_EQ(sources.size(), scenario.rig.cameras.size());
  for (auto& s : sources) s->Open();
  sim::Simulator reference(scenario, 5);
  std::vector<cv::Mat> expected;
  const auto grab = [&](std::size_t c) {
    GrabResult r = sources[c]->Grab(std::chrono::milliseconds(100));
    EXPECT_EQ(r.status, GrabStatus::kFrame);
    return r.frame;
  };
  for (int k = 0; k < 4; ++k) {
    reference.Render(&expected);
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const std::size_t c = (k + i) % sources.size();  // a different camera first each time
      const Frame f = grab(c);
      EXPECT_EQ(f.frame_id, k);
      EXPECT_EQ(f.time, SecondsToNs(k / scenario.frame_rate));
      ASSERT_EQ(f.image.size(), expected[c].size());
      EXPECT_EQ(cv::norm(f.image, expected[c], cv::NORM_INF), 0)
          << "frame " << k << " camera " << c;
    }
  }
  EXPECT_EQ(video.rendered(), 4);
  // Camera 0 runs 20 frames ahead: the others' sets 4.. stay for them up to
  // the cache's depth; camera 1's next frame (4) is long gone by then.
  for (int k = 4; k < 24; ++k) (void)grab(0);
  EXPECT_EQ(video.rendered(), 24);
  const Frame late = grab(1);
  EXPECT_EQ(late.frame_id, 4);
  EXPECT_EQ(late.image.size(), expected[1].size());
  EXPECT_EQ(cv::norm(late.image, expected[1], cv::NORM_INF), 0) << "its newest frame again (3)";
}

}  // namespace
}  // namespace skywatch
