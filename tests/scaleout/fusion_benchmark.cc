// The fusion node's work per frame set at scale (issue 22, docs/scale-out.md
// "Sizing"): 16 cameras from 4 edge nodes at 30 Hz, 20 UAVs (the simulator's
// observation mode: noise, misses, clutter, the demo's bird), every
// camera-frame one version-1 candidate message as `skywatch edge` sends it.
//
//   BM_FusionDecodeFrameSet   the 16 messages' strict decoding alone
//   BM_FusionFrameSetSerial   one thread, the fusion node's steps in order:
//                             the inbox (decode, clock check, queue), the
//                             sources and the synchroniser (frame sets by
//                             capture time), the rows, association +
//                             localisation, tracking; each part's CPU
//   BM_FusionNodeOverBroker   the real thing on the wall clock: mosquitto on
//                             127.0.0.1, 4 publishing nodes (one connection
//                             each), the fusion node's MQTT client, inbox and
//                             live SurveillancePipeline; the process's and the
//                             broker's CPU per frame set, and the latency the
//                             split adds (last message of a set sent -> the
//                             set complete and handed to fusion) apart from
//                             the fusion pipeline's own.
//
//   build/dev/tests/scaleout/fusion_benchmark
#include <benchmark/benchmark.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "engine/core/clock.h"
#include "engine/localization/frame_candidates.h"
#include "engine/pipeline/synchronizer.h"
#include "engine/tracking/frame_fusion.h"
#include "tests/scaleout/measured_fusion_node.h"
#include "tests/scaleout/simulated_edges.h"
#include "tests/scaleout/test_broker.h"

namespace skywatch::scaleout {
namespace {

TimeNs ThreadCpuNs() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<TimeNs>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

using testing::Percentile;
using testing::WallNowNs;

constexpr int kNodes = 4, kCamerasPerNode = 4, kUavs = 20;
constexpr double kRateHz = 30;
constexpr int kWarmup = 30;  // frame sets before timing: the tracks confirmed
constexpr int kTimed = 270;  // 9 s at 30 Hz

struct Site {
  sim::Scenario scenario;
  std::vector<NodeCameras> nodes;
  std::vector<CameraId> cameras;
  std::vector<std::vector<CandidateMessage>> messages;  // [frame][camera]
  std::vector<std::vector<MqttMessage>> encoded;        // sent = time + 0.5 ms
};

Site MakeSite(int nodes, int cameras_per_node, int uavs) {
  Site s;
  testing::SimulatedSiteOptions o;
  o.nodes = nodes;
  o.cameras_per_node = cameras_per_node;
  o.uavs = uavs;
  o.rate_hz = kRateHz;
  s.scenario = testing::SimulatedSite(o);
  s.nodes = testing::SimulatedNodes(s.scenario, nodes);
  for (const auto& c : s.scenario.rig.cameras) s.cameras.push_back(c.id);
  s.messages =
      testing::SimulatedMessages(s.scenario, s.nodes, kWarmup + kTimed, 1'800'000'000'000'000'000);
  for (const auto& set : s.messages) {
    std::vector<MqttMessage> out;
    for (CandidateMessage m : set) {
      m.sent = m.time + 500'000;
      out.push_back({CandidatesTopic("bench", m.node), EncodeCandidates(m), false});
    }
    s.encoded.push_back(std::move(out));
  }
  return s;
}

// The site (4 nodes x 4 cameras, 20 UAVs) by default.
const Site& TheSite(int nodes = kNodes, int cameras_per_node = kCamerasPerNode, int uavs = kUavs) {
  static std::map<std::array<int, 3>, Site> sites;
  const std::array<int, 3> key{nodes, cameras_per_node, uavs};
  auto it = sites.find(key);
  if (it == sites.end()) it = sites.emplace(key, MakeSite(nodes, cameras_per_node, uavs)).first;
  return it->second;
}

double Candidates(const Site& site) {
  double n = 0;
  for (const auto& set : site.messages)
    for (const auto& m : set) n += static_cast<double>(m.candidates.size());
  return n / static_cast<double>(site.messages.size());
}

double Bytes(const Site& site) {
  double n = 0;
  for (const auto& set : site.encoded)
    for (const auto& m : set) n += static_cast<double>(m.payload.size());
  return n / static_cast<double>(site.encoded.size());
}

void BM_FusionDecodeFrameSet(benchmark::State& state) {
  const Site& site = TheSite();
  std::size_t k = 0, rows = 0;
  for (auto _ : state) {
    for (const MqttMessage& m : site.encoded[k % site.encoded.size()])
      rows += DecodeCandidates(m.payload, m.topic).candidates.size();
    ++k;
  }
  state.counters["candidates_per_set"] = Candidates(site);
  state.counters["bytes_per_set"] = Bytes(site);
  benchmark::DoNotOptimize(rows);
}
BENCHMARK(BM_FusionDecodeFrameSet)->Unit(benchmark::kMicrosecond);

// The inbox, sources, synchroniser and fusion of one node, driven in order
// from this thread: exactly the work of the live fusion node per frame set,
// without its threads' hand-offs.
struct SerialFusionNode {
  explicit SerialFusionNode(const Site& site)
      : rig(std::make_shared<const Rig>(site.scenario.rig)),
        inbox([&] {
          InboxOptions o;
          o.site = "bench";
          o.cameras = site.cameras;
          o.nodes = site.nodes;
          o.now = [this] { return now; };
          o.log = [](const std::string&) {};
          return o;
        }()),
        sync(static_cast<int>(site.cameras.size()),
             FusionPipelineOptions(5'000'000, 100'000'000).acquisition.sync),
        fusion(rig, FusionOptions{}) {
    for (int c = 0; c < static_cast<int>(site.cameras.size()); ++c) {
      sources.push_back(inbox.Source(c));
      sources.back()->Open();
      observe.push_back(inbox.Observations()(c));
    }
  }

  // Frame set k; this thread's CPU time in each part added to `ns[part]`
  // (CPU, not wall time: the numbers hold on a loaded machine).
  void Run(const Site& site, std::size_t k, std::int64_t ns[5]) {
    const auto& set = site.encoded[k];
    TimeNs t0 = ThreadCpuNs();
    now = site.messages[k][0].time + 700'000;  // 0.2 ms after the send
    for (const MqttMessage& m : set) inbox.Receive(m);
    TimeNs t1 = ThreadCpuNs();
    for (int c = 0; c < static_cast<int>(sources.size()); ++c) {
      GrabResult g = sources[static_cast<std::size_t>(c)]->Grab(std::chrono::milliseconds(0));
      Frame f = std::move(g.frame);
      f.camera = c;
      sync.Add(std::move(f), SteadyNowNs());
    }
    std::vector<FrameSet> ready = sync.Poll(SteadyNowNs());
    TimeNs t2 = ThreadCpuNs();
    std::vector<Observation2d> rows;
    for (const FrameSet& s : ready) {
      for (std::size_t c = 0; c < s.frames.size(); ++c) {
        if (!s.frames[c]) continue;
        for (Observation2d row : observe[c](*s.frames[c])) {
          row.camera = rig->cameras[c].id;  // as the pipeline's detect stage does
          rows.push_back(std::move(row));
        }
      }
      const FrameCandidates candidates = MakeFrameCandidates(s.index, s.time, *rig, rows);
      TimeNs t3 = ThreadCpuNs();
      const std::vector<LocalizedPoint> points = fusion.Localize(candidates);
      TimeNs t4 = ThreadCpuNs();
      tracks = fusion.Track(candidates, points);
      TimeNs t5 = ThreadCpuNs();
      ns[2] += t3 - t2;
      ns[3] += t4 - t3;
      ns[4] += t5 - t4;
      sets += 1;
      complete += s.Count() == static_cast<int>(sources.size());
      this->points += static_cast<std::int64_t>(points.size());
      rows.clear();
      t2 = t5;
    }
    ns[0] += t1 - t0;
    ns[1] += t2 - t1;
  }

  std::shared_ptr<const Rig> rig;
  TimeNs now = 0;
  CandidateInbox inbox;
  Synchronizer sync;
  FrameFusion fusion;
  std::vector<std::unique_ptr<FrameSource>> sources;
  std::vector<ObservationFunction> observe;
  std::vector<TrackState> tracks;
  std::int64_t sets = 0, complete = 0, points = 0;
};

void BM_FusionFrameSetSerial(benchmark::State& state) {
  const Site& site = TheSite(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                             static_cast<int>(state.range(2)));
  SerialFusionNode node(site);
  std::int64_t ns[5] = {0, 0, 0, 0, 0};
  std::size_t k = 0;
  for (; k < kWarmup; ++k) node.Run(site, k, ns);
  std::fill(ns, ns + 5, 0);
  node.sets = node.complete = node.points = 0;
  std::int64_t tracks = 0;
  for (auto _ : state) {
    node.Run(site, k++, ns);
    tracks += static_cast<std::int64_t>(node.tracks.size());
  }
  const double n = static_cast<double>(state.iterations());
  // The sync part is measured from the inbox's end to the rows' start; the
  // fusion parts separately (their sum plus the inbox is the set's CPU).
  state.counters["inbox_us"] = static_cast<double>(ns[0]) * 1e-3 / n;
  state.counters["sync_us"] = static_cast<double>(ns[1] - ns[2] - ns[3] - ns[4]) * 1e-3 / n;
  state.counters["rows_us"] = static_cast<double>(ns[2]) * 1e-3 / n;
  state.counters["localize_us"] = static_cast<double>(ns[3]) * 1e-3 / n;
  state.counters["track_us"] = static_cast<double>(ns[4]) * 1e-3 / n;
  state.counters["sets"] = static_cast<double>(node.sets);
  state.counters["complete"] = static_cast<double>(node.complete);
  state.counters["points_per_set"] = static_cast<double>(node.points) / n;
  state.counters["tracks_per_set"] = static_cast<double>(tracks) / n;
  state.counters["candidates_per_set"] = Candidates(site);
  if (node.sets != static_cast<std::int64_t>(n)) state.SkipWithError("frame sets lost");
}
BENCHMARK(BM_FusionFrameSetSerial)
    ->ArgNames({"nodes", "cameras_per_node", "uavs"})
    ->Args({kNodes, kCamerasPerNode, kUavs})
    ->Args({2, 4, 20})  // how it scales: 8 and 32 cameras, 10 UAVs
    ->Args({8, 4, 20})
    ->Args({4, 4, 10})
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(kTimed);

double CpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// utime + stime of process `pid`, seconds (0 if unreadable).
double ProcessCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; fields >> f; ++i) {
    if (i == 14) utime = std::stod(f);
    if (i == 15) {
      stime = std::stod(f);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

void BM_FusionNodeOverBroker(benchmark::State& state) {
  const Site& site = TheSite(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                             static_cast<int>(state.range(2)));
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("skywatch-fusion-bench-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (auto _ : state) {
    testing::Broker broker(dir);
    if (!testing::Accepts(broker.port)) {
      state.SkipWithError(("no broker: " + broker.process->Log()).c_str());
      return;
    }
    testing::MeasuredFusionNode fusion(site.scenario, site.nodes, broker.Settings(), "bench");

    // The edges' frames from 1.5 s on, on the wall clock.
    const TimeNs start = WallNowNs() + 1'500'000'000;
    std::vector<std::vector<CandidateMessage>> messages = site.messages;
    const TimeNs period = SecondsToNs(1.0 / kRateHz);
    for (std::size_t k = 0; k < messages.size(); ++k)
      for (CandidateMessage& m : messages[k]) m.time = start + static_cast<TimeNs>(k) * period;
    testing::SimulatedEdges edges(broker.Settings(), "bench", site.nodes, site.cameras,
                                  std::move(messages), kRateHz);
    while (WallNowNs() < start - 200'000'000)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double cpu0 = CpuSeconds(), broker0 = ProcessCpuSeconds(broker.process->pid());
    while (!edges.done()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last sets drain
    const double cpu = CpuSeconds() - cpu0;
    const double broker_cpu = ProcessCpuSeconds(broker.process->pid()) - broker0;
    fusion.Stop();
    const PipelineStats stats = fusion.Stats();
    const testing::SplitLatency latency = fusion.Latency();
    const double n = static_cast<double>(fusion.sets());
    state.counters["sets"] = n;
    state.counters["complete"] = static_cast<double>(stats.complete_sets);
    state.counters["partial"] = static_cast<double>(stats.partial_sets);
    state.counters["tracks_per_set"] = static_cast<double>(fusion.tracks()) / std::max(1.0, n);
    state.counters["cpu_us_per_set"] = 1e6 * cpu / std::max(1.0, n);
    state.counters["broker_cpu_us_per_set"] = 1e6 * broker_cpu / std::max(1.0, n);
    state.counters["transit_p50_ms"] = Percentile(latency.transit_ms, 0.5);
    state.counters["transit_p99_ms"] = Percentile(latency.transit_ms, 0.99);
    state.counters["added_p50_ms"] = Percentile(latency.added_ms, 0.5);
    state.counters["added_p99_ms"] = Percentile(latency.added_ms, 0.99);
    state.counters["set_forming_p50_ms"] = Percentile(latency.forming_ms, 0.5);
    state.counters["set_forming_p99_ms"] = Percentile(latency.forming_ms, 0.99);
    state.counters["pipeline_mean_ms"] = stats.latency.mean_ms;
    state.counters["pipeline_p99_ms"] = stats.latency.p99_ms;
    broker.process->Kill(SIGTERM);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_FusionNodeOverBroker)
    ->ArgNames({"nodes", "cameras_per_node", "uavs"})
    ->Args({kNodes, kCamerasPerNode, kUavs})
    ->Args({2, 2, 3})  // the demo's size: what the split adds, little else running
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace skywatch::scaleout

BENCHMARK_MAIN();
