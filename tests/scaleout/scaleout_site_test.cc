// The scale-out end to end (issue 22, docs/scale-out.md): a password-protected
// mosquitto on 127.0.0.1, three `skywatch edge` processes on the demo
// preset's four cameras (simulated detections, one wall-clock trigger) and
// the fusion node's engine in this process; its tracks against a
// single-process run of the same frames, then one edge killed for 5 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"
#include "server/app/mqtt_site_engine.h"
#include "server/scaleout/candidate_recording.h"
#include "tests/metrics/mot_metrics.h"
#include "tests/scaleout/fusion_site.h"
#include "tests/scaleout/simulated_edges.h"
#include "tests/scaleout/test_broker.h"

namespace skywatch::scaleout {
namespace {

namespace fs = std::filesystem;
TimeNs WallNow() { return testing::WallNowNs(); }
using testing::Accepts;
using testing::Broker;
using testing::ChildProcess;
using testing::Collected;
using testing::FusionSite;
using testing::StartEdge;
using testing::TestDir;
using testing::WaitUntil;
using testing::Write;

// Frame k's tracks as MOT hypotheses, the truth of the same seed.
std::vector<metrics::MotFrame> Frames(const sim::Scenario& scenario,
                                      const std::map<std::int64_t, events::TrackUpdate>& by_frame,
                                      std::int64_t frames) {
  sim::Simulator truth(scenario, 1);
  std::vector<metrics::MotFrame> out;
  for (std::int64_t k = 0; k < frames; ++k) {
    const sim::FrameTruth t = truth.Skip();
    metrics::MotFrame f;
    for (std::size_t i = 0; i < t.uavs.size(); ++i)
      f.truth.push_back({static_cast<std::int64_t>(i), t.uavs[i].state.position});
    for (const auto& b : t.birds) f.dont_care.push_back({0, b.state.position});
    const auto it = by_frame.find(k);
    if (it != by_frame.end()) {
      for (const auto& track : it->second.tracks)
        f.hypotheses.push_back(
            {track.id, Eigen::Vector3d(track.position[0], track.position[1], track.position[2])});
    }
    // The first frames are the live pipeline's start-up (a set can be
    // dropped while the first is being fused, the tracks then confirm a
    // frame later): scored from frame 10 on, the ids over every frame.
    if (k >= 10) out.push_back(std::move(f));
  }
  return out;
}

TEST(ScaleOutSite, ThreeEdgesAndAFusionNodeTrackAsOneProcessAndSurviveALostNode) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  ASSERT_EQ(scenario.rig.cameras.size(), 4u);
  const double fps = scenario.frame_rate;
  const fs::path dir = TestDir("scaleout");
  Broker broker(dir);
  ASSERT_TRUE(Accepts(broker.port)) << broker.process->Log();

  // The fusion node (this process).
  server::SiteConfig site =
      FusionSite("scaleout-test", "t", scenario, broker,
                 {{"e1", {"cam1", "cam2"}}, {"e2", {"cam3"}}, {"e3", {"cam4"}}});
  site.mqtt.record = (dir / "candidates.jsonl").string();
  events::EventBus bus;
  Collected got;
  got.Subscribe(bus);

  // The fusion node first: it sees every frame from the first.
  auto engine = server::StartMqttSiteEngine(bus, site);
  // Three edges on one wall-clock trigger 2.5 s from now.
  const TimeNs start = (WallNow() / 1'000'000 + 2500) * 1'000'000;
  std::map<std::string, std::unique_ptr<ChildProcess>> edges;
  const auto start_edge = [&](const std::string& name) {
    for (const auto& node : site.mqtt.nodes)
      if (node.node == name) edges[name] = StartEdge(dir, broker, site, node, start);
  };
  for (const char* node : {"e1", "e2", "e3"}) start_edge(node);

  // Phase 1: 6 s of every node.
  const TimeNs kill_at = start + 6'000'000'000;
  std::this_thread::sleep_for(std::chrono::nanoseconds(kill_at - WallNow()));
  for (const char* node : {"e1", "e2", "e3"}) EXPECT_EQ(got.NodeState(node), "online") << node;
  EXPECT_EQ(got.CameraState("cam4"), "ok");
  edges["e3"]->Kill(SIGKILL);  // no clean stop: the broker's last will tells
  const TimeNs killed = WallNow();
  EXPECT_TRUE(WaitUntil([&] { return got.CameraState("cam4") == "lost"; }, 3.0))
      << got.CameraState("cam4");
  EXPECT_EQ(got.NodeState("e3"), "lost");
  EXPECT_EQ(got.CameraState("cam1"), "ok");
  std::this_thread::sleep_for(std::chrono::nanoseconds(killed + 5'000'000'000 - WallNow()));
  start_edge("e3");
  const TimeNs restarted = WallNow();
  EXPECT_TRUE(WaitUntil([&] { return got.CameraState("cam4") == "ok"; }, 6.0))
      << got.CameraState("cam4") << "\n"
      << edges["e3"]->Log();
  EXPECT_EQ(got.NodeState("e3"), "online");
  std::cerr << "cam4 back " << static_cast<double>(WallNow() - restarted) * 1e-9
            << " s after the restart\n";
  // The split's added latency as the fusion node reports it (its /health,
  // /metrics): measured over the frame sets that reached fusion.
  std::optional<events::HealthUpdate> last_health;
  std::int64_t sets_by_then = 0;
  {
    std::lock_guard<std::mutex> lock(got.mutex);
    last_health = got.health;
    for (const auto& u : got.tracks) sets_by_then += last_health && u.t <= last_health->t;
  }
  for (auto& [node, edge] : edges) EXPECT_EQ(edge->Kill(SIGTERM), 0) << node << edge->Log();
  engine.reset();
  broker.process->Kill(SIGTERM);
  ASSERT_TRUE(last_health && last_health->split_latency);
  const events::SplitLatency split = *last_health->split_latency;
  std::cerr << "added latency of the split (the fusion node's statistic, " << split.sets
            << " frame sets): p50 " << split.p50_ms << " ms, p99 " << split.p99_ms << " ms, max "
            << split.max_ms << " ms\n";
  // Every set that reached fusion is measured (a few more may be in fusion
  // while the health is taken); no timing bound here: speed is measured by
  // the benchmarks and deploy/measure-split-latency.sh.
  EXPECT_GE(split.sets, sets_by_then - sets_by_then / 50);
  EXPECT_LE(split.sets, sets_by_then + 10);
  EXPECT_GT(split.p50_ms, 0);
  EXPECT_LE(split.p50_ms, split.p99_ms);
  EXPECT_LE(split.p99_ms, split.max_ms);
  EXPECT_TRUE(std::isfinite(split.max_ms));
  EXPECT_LT(split.max_ms, 10'000);  // plausible: no unit or clock mix-up (not a timing bound)

  // The fusion node's tracks by trigger tick.
  std::map<std::int64_t, events::TrackUpdate> fused;
  std::int64_t outage_updates = 0, split_sets = 0;
  std::int64_t outage_with_tracks = 0;
  for (const auto& u : got.tracks) {
    const std::int64_t k = std::llround((u.t - NsToSeconds(start)) * fps);
    if (fused.count(k)) ++split_sets;  // one instant in two frame sets
    fused[k] = u;
    const TimeNs t = SecondsToNs(u.t);
    if (t > killed + 1'000'000'000 && t < killed + 5'000'000'000) {
      ++outage_updates;
      if (!u.tracks.empty()) ++outage_with_tracks;
    }
  }
  // The others go on: a frame set every tick of the outage, with tracks.
  EXPECT_GT(outage_updates, 0.9 * 4 * fps);
  EXPECT_GT(outage_with_tracks, 0.9 * outage_updates);

  // The single-process run of the same frames: the demo's simulated
  // observations in one SurveillancePipeline, every frame.
  const std::int64_t frames = static_cast<std::int64_t>(6 * fps) - 2;
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.pipeline = PipelineOptions::Offline();
  options.detectors = simulated.Detectors();
  std::map<std::int64_t, events::TrackUpdate> single;
  SurveillancePipeline reference(scenario.rig, simulated.Sources(0, frames), options,
                                 [&](SurveillanceResult& r) { single[r.frame] = r.update; });
  reference.Start();
  reference.Wait();
  reference.Stop();
  ASSERT_EQ(static_cast<std::int64_t>(single.size()), frames);

  // Frames missing in fusion: at the start (the first 10, as for MOTA: a set
  // can be dropped while the live pipeline fuses its first one; twice seen
  // on a loaded machine, frames 1 and 2) and after it.
  std::int64_t missing = 0, missing_at_start = 0, present = 0, same_ids = 0;
  std::set<TrackId> ids_single, ids_fused;
  for (std::int64_t k = 0; k < frames; ++k) {
    std::set<TrackId> a, b;
    for (const auto& t : single[k].tracks) a.insert(t.id);
    const auto it = fused.find(k);
    if (it == fused.end()) {
      std::cerr << "frame " << k << " missing in fusion\n";
      ++(k < 10 ? missing_at_start : missing);
      continue;
    }
    ++present;
    for (const auto& t : it->second.tracks) b.insert(t.id);
    ids_single.insert(a.begin(), a.end());
    ids_fused.insert(b.begin(), b.end());
    if (a == b) {
      ++same_ids;
    } else {
      std::cerr << "frame " << k << ": " << a.size() << " tracks single, " << b.size()
                << " fused\n";
    }
  }
  const auto mot_single = metrics::ComputeClearMot(Frames(scenario, single, frames), 2.0);
  const auto mot_fused = metrics::ComputeClearMot(Frames(scenario, fused, frames), 2.0);
  std::vector<TimeNs> latency = got.latency;
  std::sort(latency.begin(), latency.end());
  const double p99_ms =
      latency.empty() ? 0 : static_cast<double>(latency[latency.size() * 99 / 100]) * 1e-6;
  std::cerr << "frames " << frames << ", split sets " << split_sets << ", missing in fusion "
            << missing_at_start << " at the start and " << missing << " after, same ids "
            << same_ids << "; MOTA single " << mot_single.mota << " fused " << mot_fused.mota
            << "; capture-to-track p99 " << p99_ms << " ms\n";
  EXPECT_GT(mot_single.mota, 0.5);  // a real scenario, tracked
  EXPECT_NEAR(mot_fused.mota, mot_single.mota, 0.01);
  EXPECT_EQ(ids_fused, ids_single);
  // A loaded machine may cost the live pipeline a frame set or the start of
  // a track a frame later, never a different identity.
  EXPECT_LE(missing_at_start, 5);
  EXPECT_LE(missing, frames / 50);
  EXPECT_GE(same_ids, present - present / 20);
  // The recording holds what arrived: every camera's messages of phase 1.
  EXPECT_GT(ReadCandidateRecording(site.mqtt.record).size(), static_cast<std::size_t>(4 * frames));
}

// The broker dies (SIGKILL: no clean goodbye, no persistence, so the
// retained node status is gone too) and comes back 3 s later on the same
// port: every client reconnects by itself, the fusion node subscribes again,
// the edges republish their status, and the site tracks again.
TEST(ScaleOutSite, BrokerRestartIsSurvivedByEveryNode) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  const fs::path dir = TestDir("scaleout-broker");
  Broker broker(dir);
  ASSERT_TRUE(Accepts(broker.port)) << broker.process->Log();
  const server::SiteConfig site = FusionSite("broker-restart", "b", scenario, broker,
                                             {{"n1", {"cam1", "cam2"}}, {"n2", {"cam3", "cam4"}}});
  events::EventBus bus;
  Collected got;
  got.Subscribe(bus);
  auto engine = server::StartMqttSiteEngine(bus, site);
  const TimeNs start = (WallNow() / 1'000'000 + 2000) * 1'000'000;
  std::vector<std::unique_ptr<ChildProcess>> edges;
  for (const auto& node : site.mqtt.nodes)
    edges.push_back(StartEdge(dir, broker, site, node, start));
  const auto tracked_since = [&](TimeNs since) {
    std::lock_guard<std::mutex> lock(got.mutex);
    int n = 0;
    for (const auto& u : got.tracks) n += SecondsToNs(u.t) > since && !u.tracks.empty();
    return n;
  };
  const auto all_ok = [&] {
    for (const char* cam : {"cam1", "cam2", "cam3", "cam4"})
      if (got.CameraState(cam) != "ok") return false;
    return got.NodeState("n1") == "online" && got.NodeState("n2") == "online";
  };
  ASSERT_TRUE(WaitUntil([&] { return all_ok() && tracked_since(start) > 30; }, 15.0))
      << edges[0]->Log();

  broker.process->Kill(SIGKILL);
  const TimeNs down = WallNow();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  broker.Start();
  ASSERT_TRUE(Accepts(broker.port)) << broker.process->Log();
  const TimeNs up = WallNow();
  // Back within a few reconnect periods (libmosquitto retries every 1-2 s):
  // every camera ok, every node online, tracks on most frame sets.
  EXPECT_TRUE(WaitUntil([&] { return all_ok() && tracked_since(up) > 2 * 15; }, 12.0))
      << "cam1 " << got.CameraState("cam1") << ", cam3 " << got.CameraState("cam3") << ", n1 "
      << got.NodeState("n1") << ", n2 " << got.NodeState("n2") << ", sets with tracks since "
      << tracked_since(up) << "\n"
      << edges[0]->Log() << broker.process->Log();
  std::cerr << "broker down " << static_cast<double>(up - down) * 1e-9
            << " s; site whole and tracking again " << static_cast<double>(WallNow() - up) * 1e-9
            << " s after it came back\n";
  for (auto& edge : edges) EXPECT_EQ(edge->Kill(SIGTERM), 0) << edge->Log();
  engine.reset();
  broker.process->Kill(SIGTERM);
}

// Record and replay (docs/scale-out.md "Record and replay"): a live fusion
// run over the broker (two nodes publishing the demo's simulated candidates
// in this process) records its candidate stream; a fusion node with
// "replay" re-runs it at the recorded pace, through the same inbox with the
// recorded arrival times as its clock. The frame sets come out as they did
// live, so do the tracks: the same ids at the same instants, the same
// positions.
TEST(ScaleOutSite, ReplayOfARecordedRunGivesTheLiveTracks) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  const fs::path dir = TestDir("scaleout-replay");
  Broker broker(dir);
  ASSERT_TRUE(Accepts(broker.port)) << broker.process->Log();
  server::SiteConfig site =
      FusionSite("replay-test", "r", scenario, broker, testing::SimulatedNodes(scenario, 2));
  site.mqtt.record = (dir / "candidates.jsonl").string();
  std::vector<CameraId> cameras;
  for (const auto& c : scenario.rig.cameras) cameras.push_back(c.id);

  // Live: 4 s of frames, from 1.5 s on (the nodes connect meanwhile).
  events::EventBus live_bus;
  Collected live;
  live.Subscribe(live_bus);
  {
    auto engine = server::StartMqttSiteEngine(live_bus, site);
    const TimeNs start = (WallNow() / 1'000'000 + 1500) * 1'000'000;
    testing::SimulatedEdges edges(
        broker.Settings(), site.mqtt.site, site.mqtt.nodes, cameras,
        testing::SimulatedMessages(scenario, site.mqtt.nodes,
                                   static_cast<std::int64_t>(4 * scenario.frame_rate), start),
        scenario.frame_rate);
    ASSERT_TRUE(WaitUntil([&] { return edges.done(); }, 15.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last sets drain
  }
  broker.process->Kill(SIGTERM);
  const auto recorded = ReadCandidateRecording(site.mqtt.record);
  ASSERT_FALSE(recorded.empty());
  const double span_s = static_cast<double>(recorded.back().at - recorded.front().at) * 1e-9;

  // Replay: no broker at all.
  site.mqtt.replay = site.mqtt.record;
  site.mqtt.record.clear();
  events::EventBus replay_bus;
  Collected replayed;
  replayed.Subscribe(replay_bus);
  {
    auto engine = server::StartMqttSiteEngine(replay_bus, site);
    std::this_thread::sleep_for(std::chrono::duration<double>(span_s));
    WaitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(replayed.mutex);
          return replayed.tracks.size() >= live.tracks.size();
        },
        5.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }

  const auto by_time = [](Collected& c) {
    std::lock_guard<std::mutex> lock(c.mutex);
    std::map<double, events::TrackUpdate> out;
    for (const auto& u : c.tracks) out[u.t] = u;
    return out;
  };
  const auto a = by_time(live), b = by_time(replayed);
  std::int64_t common = 0, same_ids = 0, tracked = 0;
  double worst_m = 0;
  for (const auto& [t, u] : a) {
    const auto it = b.find(t);
    if (it == b.end()) continue;
    ++common;
    tracked += !u.tracks.empty();
    std::map<TrackId, Eigen::Vector3d> live_tracks;
    for (const auto& track : u.tracks)
      live_tracks[track.id] = {track.position[0], track.position[1], track.position[2]};
    bool same = live_tracks.size() == it->second.tracks.size();
    for (const auto& track : it->second.tracks) {
      const auto l = live_tracks.find(track.id);
      if (l == live_tracks.end()) {
        same = false;
        continue;
      }
      worst_m = std::max(worst_m, (l->second - Eigen::Vector3d(track.position[0], track.position[1],
                                                               track.position[2]))
                                      .norm());
    }
    same_ids += same;
  }
  std::cerr << "recorded " << recorded.size() << " messages over " << span_s << " s; frame sets "
            << a.size() << " live, " << b.size() << " replayed, " << common << " in both, "
            << same_ids << " with the same ids, " << tracked
            << " with tracks; largest position difference " << worst_m << " m\n";
  const auto frames = static_cast<std::int64_t>(4 * scenario.frame_rate);
  EXPECT_GE(static_cast<std::int64_t>(a.size()), frames - frames / 20);
  EXPECT_GE(common, static_cast<std::int64_t>(a.size()) - frames / 50);
  EXPECT_GT(tracked, common / 2);  // a real scenario, tracked
  EXPECT_EQ(same_ids, common);
  EXPECT_LT(worst_m, 1e-6);
}

TEST(ScaleOutSite, EdgeConfigNamingAnUnknownSourceExitsTwo) {
  const fs::path dir = fs::path(SKYWATCH_TEST_TMP) / ("scaleout-bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Write(dir / "edge.json",
        "{\"node\": \"e1\", \"site\": \"t\", \"broker\": {\"port\": 1}, \"source\": {\"type\": "
        "\"firewire\"}}");
  ChildProcess edge({SKYWATCH_BINARY, "edge", "--config", (dir / "edge.json").string()},
                    (dir / "edge.log").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  int status = -1;
  for (int i = 0; i < 200; ++i) {
    // The process exits at once: reap it through Kill(0) (a no-op signal).
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (edge.Log().find('\n') != std::string::npos) {
      status = edge.Kill(0);
      break;
    }
  }
  EXPECT_EQ(status, 2) << edge.Log();
  EXPECT_NE(edge.Log().find("edge.json: source.type: expected \"demo\", \"video\", \"aravis\""),
            std::string::npos)
      << edge.Log();
  EXPECT_NE(edge.Log().find("\"firewire\""), std::string::npos) << edge.Log();
}

}  // namespace
}  // namespace skywatch::scaleout
