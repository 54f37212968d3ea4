// Hand-over over the broker (issue 22: "tracks hand over between them
// without a new id when coverage overlaps"): the two arrays of
// two_arrays.h, each one `skywatch edge` process (e1: array A, e2: array
// B) on the same scenario file and wall-clock trigger, a loopback mosquitto
// and the fusion node's engine in this process. The UAV flies from A's
// coverage through the overlap into B's; the fusion node's tracks against
// the simulator's truth: one id all the way.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>
#include <vector>

#include "server/app/mqtt_site_engine.h"
#include "tests/scaleout/fusion_site.h"
#include "tests/scaleout/two_arrays.h"

namespace skywatch::scaleout {
namespace {

using testing::Accepts;
using testing::Broker;
using testing::ChildProcess;
using testing::Collected;
using testing::Crossing;

TEST(ScaleOutHandover, TwoEdgeProcessesOneTrackIdAcrossOverlappingArrays) {
  const std::string scenario_json = testing::TwoArraysJson(50);
  const sim::Scenario scenario = sim::ScenarioFromJson(scenario_json, "two arrays");
  ASSERT_EQ(scenario.rig.cameras.size(), 8u);
  const std::filesystem::path dir = testing::TestDir("scaleout-handover");
  const std::filesystem::path scenario_file = dir / "two-arrays.json";
  testing::Write(scenario_file, scenario_json);
  Broker broker(dir);
  ASSERT_TRUE(Accepts(broker.port)) << broker.process->Log();
  const server::SiteConfig site = testing::FusionSite("handover-test", "h", scenario, broker,
                                                      testing::SimulatedNodes(scenario, 2));
  ASSERT_EQ(site.mqtt.nodes[0].cameras.size(), 4u);  // e1: array A, e2: array B
  events::EventBus bus;
  Collected got;
  got.Subscribe(bus);
  auto engine = server::StartMqttSiteEngine(bus, site);

  // The flight, less its last second: 13 s at 15 Hz from a trigger 2.5 s on.
  const double fps = scenario.frame_rate;
  const auto frames = static_cast<std::int64_t>((scenario.duration_s - 1) * fps);
  const TimeNs start = (testing::WallNowNs() / 1'000'000 + 2500) * 1'000'000;
  std::vector<std::unique_ptr<ChildProcess>> edges;
  for (const auto& node : site.mqtt.nodes)
    edges.push_back(testing::StartEdge(dir, broker, site, node, start, scenario_file.string()));
  const TimeNs end = start + SecondsToNs(static_cast<double>(frames) / fps) + 1'000'000'000;
  std::this_thread::sleep_for(std::chrono::nanoseconds(end - testing::WallNowNs()));
  EXPECT_EQ(got.NodeState("e1"), "online");
  EXPECT_EQ(got.NodeState("e2"), "online");
  for (auto& edge : edges) EXPECT_EQ(edge->Kill(SIGTERM), 0) << edge->Log();
  engine.reset();
  broker.process->Kill(SIGTERM);

  // The fusion node's tracks by trigger tick (t: capture time, wall clock).
  std::map<std::int64_t, std::vector<events::TrackState>> tracks;
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    for (const auto& u : got.tracks) {
      const std::int64_t k = std::llround((u.t - NsToSeconds(start)) * fps);
      if (k >= 0 && k < frames) tracks[k] = u.tracks;
    }
  }
  std::cerr << "frame sets fused " << tracks.size() << " of " << frames << "\n";
  Crossing c = testing::ScoreCrossing(scenario, tracks, frames);
  // The geometry (the simulator's, as offline): A alone, then both, then B.
  ASSERT_GE(c.seen.at('A'), 20);
  ASSERT_GE(c.seen.at('2'), 10);
  ASSERT_GE(c.seen.at('B'), 20);
  EXPECT_GE(static_cast<std::int64_t>(tracks.size()), frames - frames / 20);
  EXPECT_EQ(c.ids.size(), 1u) << "a new id at the hand-over";
  int matched = 0;
  for (const auto& [who, n] : c.matched) matched += n;
  // A live site on a loaded machine may lose a few sets, never the identity.
  EXPECT_GE(matched, c.scored - c.scored / 10);
  EXPECT_GE(c.matched['A'], 10);
  EXPECT_GE(c.matched['2'], c.seen.at('2') / 2);
  EXPECT_GE(c.matched['B'], c.seen.at('B') - c.seen.at('B') / 10);
  EXPECT_EQ(c.extra, 0);
}

}  // namespace
}  // namespace skywatch::scaleout
