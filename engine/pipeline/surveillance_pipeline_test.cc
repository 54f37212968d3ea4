// The surveillance pipeline with the real localisation and tracking stages,
// fed by the simulator's candidates (observation mode): tracks against the
// simulator's truth, and a camera that fails mid-run and comes back.
#include "engine/pipeline/surveillance_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <thread>

#include "engine/pipeline/simulated_cameras.h"
#include "engine/sim/presets.h"

namespace skywatch {
namespace {

double Distance(const sim::ObjectTruth& o, const std::array<double, 3>& p) {
  return (o.state.position - Eigen::Vector3d(p[0], p[1], p[2])).norm();
}

// Distance from `p` to the nearest flying object of the truth (the demo's
// bird flies like a drone and is tracked as one: a real moving target).
double NearestObject(const sim::FrameTruth& truth, const std::array<double, 3>& p) {
  double best = 1e9;
  for (const auto& u : truth.uavs) best = std::min(best, Distance(u, p));
  for (const auto& b : truth.birds) best = std::min(best, Distance(b, p));
  return best;
}

TEST(SurveillancePipeline, DemoPresetTracksEveryUavNearTheTruth) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.detectors = simulated.Detectors();
  std::vector<SurveillanceResult> results;
  SurveillancePipeline pipeline(simulated.rig(), simulated.Sources(0, 150), options,
                                [&](SurveillanceResult& r) { results.push_back(std::move(r)); });
  pipeline.Start();
  pipeline.Wait();
  EXPECT_EQ(pipeline.FirstStageError(), "");
  ASSERT_EQ(results.size(), 150u);

  sim::Simulator truth_sim(scenario, 1);
  int uavs_tracked_at_end = 0;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const SurveillanceResult& r = results[k];
    const sim::FrameTruth truth = truth_sim.Skip();
    EXPECT_EQ(r.frame, static_cast<FrameIndex>(k));
    EXPECT_EQ(r.time, SecondsToNs(k / scenario.frame_rate));
    EXPECT_EQ(r.update.frame, r.frame);
    ASSERT_EQ(r.update.tracks.size(), r.tracks.size());
    for (std::size_t i = 0; i < r.tracks.size(); ++i) {
      // Simulated candidates carry no class: every track is unknown, 1 (docs/tracking.md
      // "Track class"), in the event as in the tracker's report.
      EXPECT_EQ(r.tracks[i].target_class, TargetClass::kUnknown);
      EXPECT_EQ(r.tracks[i].class_score, 1.0);
      EXPECT_EQ(r.update.tracks[i].target_class, r.tracks[i].target_class);
      EXPECT_EQ(r.update.tracks[i].class_score, r.tracks[i].class_score);
    }
    for (const auto& t : r.update.tracks) {
      if (t.state == "confirmed") {
        EXPECT_LT(NearestObject(truth, t.position), 1.0) << "frame " << k;
      }
    }
    if (k + 1 == results.size()) {
      for (const auto& u : truth.uavs) {
        bool tracked = false;
        for (const auto& t : r.update.tracks) tracked |= Distance(u, t.position) < 1.0;
        uavs_tracked_at_end += tracked;
      }
    }
  }
  EXPECT_EQ(uavs_tracked_at_end, static_cast<int>(scenario.uavs.size()));

  const PipelineStats stats = pipeline.Stats();
  EXPECT_EQ(stats.complete_sets, 150);
  std::set<std::string> names;
  for (const auto& s : stats.stages) names.insert(s.name);
  for (const char* n : {"capture[cam1]", "detect[cam1]", "fusion", "localize", "track", "sink"})
    EXPECT_TRUE(names.count(n)) << n;
  const events::HealthUpdate health = pipeline.Health(1.0);
  ASSERT_EQ(health.cameras.size(), scenario.rig.cameras.size());
  EXPECT_EQ(health.cameras[0].id, scenario.rig.cameras[0].id);
}

// Another camera source's frames, each passed through `hook` before it is
// delivered (a fault, a stall or a clock step injected into a real stream).
class HookedSource : public FrameSource {
 public:
  HookedSource(std::unique_ptr<FrameSource> inner, std::function<void(Frame&)> hook)
      : inner_(std::move(inner)), hook_(std::move(hook)) {}
  void Open() override { inner_->Open(); }
  GrabResult Grab(std::chrono::milliseconds timeout) override {
    GrabResult r = inner_->Grab(timeout);
    if (r.status == GrabStatus::kFrame) hook_(r.frame);
    return r;
  }
  void Close() override { inner_->Close(); }
  std::string Describe() const override { return inner_->Describe(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  std::function<void(Frame&)> hook_;
};

TEST(SurveillancePipeline, CameraThatFailsMidRunRejoinsAndTracksContinue) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.detectors = simulated.Detectors();
  options.pipeline.acquisition.capture.retry_initial = 1'000'000;  // 1 ms
  options.pipeline.acquisition.capture.backoff_factor = 1.0;
  auto sources = simulated.Sources(200, 160);  // paced: cameras stay in step
  // Camera 1's driver throws for frames [60, 80): each of those frames is
  // lost, the pipeline marks it down and re-opens it.
  sources[1] = std::make_unique<HookedSource>(std::move(sources[1]), [](Frame& f) {
    if (f.frame_id >= 60 && f.frame_id < 80) throw std::runtime_error("cable pulled");
  });
  std::vector<SurveillanceResult> results;
  SurveillancePipeline pipeline(simulated.rig(), std::move(sources), options,
                                [&](SurveillanceResult& r) { results.push_back(std::move(r)); });
  std::vector<CameraState> states;
  pipeline.SetCameraStateCallback([&](int c, CameraState s, const std::string&) {
    if (c == 1) states.push_back(s);
  });
  pipeline.Start();
  pipeline.Wait();

  // Every set is delivered; during the outage each holds exactly the three
  // healthy cameras (a down camera never stalls or drops the others), after
  // it all four again. While camera 1 is down nothing waits for it, so when
  // it rejoins, the others may have emitted a set or two without it (its
  // first frames late, by scheduling: seen once in three runs under load):
  // sets 80-84 need only the three healthy cameras.
  ASSERT_EQ(results.size(), 160u);
  std::map<FrameIndex, std::set<TrackId>> confirmed, reported;
  for (const auto& r : results) {
    const bool outage = r.frame >= 60 && r.frame < 80;
    if (r.frame >= 80 && r.frame < 85) {
      EXPECT_EQ(r.cameras & 0b1101, CameraMask{0b1101}) << r.frame;
    } else {
      EXPECT_EQ(r.cameras, outage ? CameraMask{0b1101} : CameraMask{0b1111}) << r.frame;
    }
    for (const auto& t : r.update.tracks) {
      reported[r.frame].insert(t.id);
      if (t.state == "confirmed") confirmed[r.frame].insert(t.id);
    }
  }
  // Track continuity: every track confirmed before the fault is reported,
  // with the same id, in every set of the outage, and confirmed again right
  // after it (and its rejoin). With three cameras a UAV is now and then seen by one camera
  // only (a miss in another) and coasts for that set: 5 of 80 track-sets
  // here, never before the fault; at most 1 in 5 is allowed.
  ASSERT_EQ(confirmed[59].size(), 4u);
  int coasting = 0;
  for (FrameIndex k = 60; k <= 90; ++k) {
    for (TrackId id : confirmed[59]) {
      EXPECT_TRUE(reported[k].count(id)) << "track " << id << " lost at frame " << k;
      if (k >= 86) {
        EXPECT_TRUE(confirmed[k].count(id)) << "track " << id << " at frame " << k;
      }
      if (k < 80) coasting += confirmed[k].count(id) ? 0 : 1;
    }
  }
  EXPECT_LE(coasting, 16);
  // Counted: camera 1 marked down once, re-opened for each failing frame,
  // missing from the 20 sets of its outage (and at most the first sets after
  // it: its rejoin frames, counted late); no healthy camera's frame was late.
  const PipelineStats stats = pipeline.Stats();
  EXPECT_EQ(stats.cameras[1].faults, 1);
  EXPECT_EQ(stats.cameras[1].reopen_attempts, 20);
  EXPECT_GE(stats.cameras[1].missing, 20);
  EXPECT_LE(stats.cameras[1].missing, 25);
  EXPECT_EQ(stats.cameras[1].missing - 20, stats.cameras[1].late);
  EXPECT_EQ(stats.cameras[1].frames, 140);
  for (int c : {0, 2, 3}) {
    EXPECT_EQ(stats.cameras[c].late, 0) << c;
    EXPECT_EQ(stats.cameras[c].missing, 0) << c;
  }
  EXPECT_EQ(stats.complete_sets + stats.partial_sets, 160);
  // Up, down at frame 60, up again (rejoined) at frame 80, ended.
  EXPECT_EQ(states, (std::vector<CameraState>{CameraState::kUp, CameraState::kDown,
                                              CameraState::kUp, CameraState::kEnded}));
  EXPECT_EQ(pipeline.FirstStageError(), "");
}

// The demo's set-up (live policies, frame-id sync, paced sources): a camera
// that stalls for 0.4 s catches up through the trigger ticks it missed, so
// its frame k is again the others' frame k and the sets hold every camera
// again. (Paced on its own, it stayed 0.4 s behind for good and the demo
// lost every track under load.)
TEST(SurveillancePipeline, AStalledCameraRejoinsTheSameTriggerTicks) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.pipeline = PipelineOptions::Live(SyncMode::kFrameId);
  options.detectors = simulated.Detectors();
  auto sources = simulated.Sources(50, 100);
  // Camera 2's capture thread stalls once (the machine busy elsewhere).
  sources[2] = std::make_unique<HookedSource>(std::move(sources[2]), [](Frame& f) {
    if (f.frame_id == 20) std::this_thread::sleep_for(std::chrono::milliseconds(400));
  });
  std::vector<SurveillanceResult> results;
  SurveillancePipeline pipeline(simulated.rig(), std::move(sources), options,
                                [&](SurveillanceResult& r) { results.push_back(std::move(r)); });
  pipeline.Start();
  pipeline.Wait();
  ASSERT_FALSE(results.empty());
  int full_after = 0, after = 0;
  for (const auto& r : results) {
    if (r.frame < 70) continue;  // the stall ends at about frame 40
    ++after;
    full_after += r.cameras == CameraMask{0b1111} ? 1 : 0;
  }
  ASSERT_GE(after, 20);
  EXPECT_GE(full_after, after - 2) << full_after << " of " << after << " sets after the stall";
  EXPECT_EQ(pipeline.FirstStageError(), "");
}

// The stream's clock goes back an hour at set 75: tracking restarts on the
// new time line at once (before, the tracker refused every later set until
// the clock caught up: an hour without tracks), with new ids only.
TEST(SurveillancePipeline, AClockSteppedBackRestartsTheTracksAtOnce) {
  const sim::Scenario scenario = sim::PresetScenario("demo");
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.detectors = simulated.Detectors();
  auto sources = simulated.Sources(0, 150);
  constexpr std::int64_t kStepAt = 75;
  // Every camera's clock stepped back an hour at frame kStepAt (a host clock
  // step does that to host timestamps): the frames before it are an hour later.
  for (auto& s : sources) {
    s = std::make_unique<HookedSource>(std::move(s), [](Frame& f) {
      if (f.frame_id < kStepAt) f.time += SecondsToNs(3600.0);
    });
  }
  std::vector<SurveillanceResult> results;
  SurveillancePipeline pipeline(simulated.rig(), std::move(sources), options,
                                [&](SurveillanceResult& r) { results.push_back(std::move(r)); });
  pipeline.Start();
  pipeline.Wait();
  EXPECT_EQ(pipeline.FirstStageError(), "");
  EXPECT_EQ(pipeline.TimeSteps(), 1);
  ASSERT_EQ(results.size(), 150u);

  sim::Simulator truth_sim(scenario, 1);
  std::set<TrackId> before;  // every id reported before the step
  std::map<TrackId, int> after;
  int uavs_tracked_at_end = 0;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const SurveillanceResult& r = results[k];
    const sim::FrameTruth truth = truth_sim.Skip();
    const bool stepped = static_cast<std::int64_t>(k) >= kStepAt;
    for (const auto& t : r.update.tracks) {
      if (!stepped) before.insert(t.id);
      if (stepped) {
        EXPECT_FALSE(before.count(t.id)) << "track " << t.id << " outlived the step at " << k;
        ++after[t.id];
      }
      if (t.state == "confirmed") {
        EXPECT_LT(NearestObject(truth, t.position), 1.0) << "frame " << k;
      }
    }
    if (k + 1 == results.size()) {
      for (const auto& u : truth.uavs) {
        bool tracked = false;
        for (const auto& t : r.update.tracks)
          tracked |= t.state == "confirmed" && Distance(u, t.position) < 1.0;
        uavs_tracked_at_end += tracked;
      }
    }
  }
  ASSERT_FALSE(before.empty());
  EXPECT_GT(*std::min_element(before.begin(), before.end()), 0);
  EXPECT_EQ(uavs_tracked_at_end, static_cast<int>(scenario.uavs.size()));
  // Re-confirmed within a few sets of the step (as at the stream's start):
  // each UAV's new track is reported in nearly every set after it.
  int long_tracks = 0;
  for (const auto& [id, sets] : after) long_tracks += sets >= 150 - kStepAt - 10;
  EXPECT_GE(long_tracks, static_cast<int>(scenario.uavs.size()));
}

}  // namespace
}  // namespace skywatch
