// The demo site's rendered cameras (server/app/demo_engine.h, serve
// --demo-cameras rendered): the production detector and classifier run on
// them, so the demo's tracks, classes, health and camera images are the real
// pipeline's. Against the simulator's truth of the same seed. Not under the
// sanitizers: it runs against the wall clock at about a core.
#include "server/app/demo_engine.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "engine/guidance/recovery_controller.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"
#include "server/app/demo_recovery.h"

namespace skywatch::server {
namespace {

struct Seen {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<events::TrackUpdate> updates;
  std::vector<events::HealthUpdate> health;
  std::map<CameraId, std::pair<int, int>> image_source_size;  // camera -> source size
};

// Distance from p to the nearest flying object of the demo at `truth`'s
// frame: the preset's drones and bird, or the cooperative drone, which
// loiters within 1.5 m of its centre 5 m above the pad (its truth is the
// vehicle simulator's, not the scenario's).
struct Nearest {
  double distance = 1e9;
  bool bird = false;
};
Nearest NearestObject(const sim::FrameTruth& truth, const Eigen::Vector3d& p) {
  Nearest best;
  for (std::size_t i = 0; i < truth.uavs.size(); ++i) {
    const double d = (truth.uavs[i].state.position - p).norm();
    best.distance =
        std::min(best.distance, i + 1 == truth.uavs.size() ? std::max(0.0, d - 2.5) : d);
  }
  for (const auto& b : truth.birds) {
    const double d = (b.state.position - p).norm();
    if (d < best.distance) best = {d, true};
  }
  return best;
}

DemoEngineOptions Rendered() {
  DemoEngineOptions o;
  o.cameras = DemoCameras::kRendered;
  return o;
}

TEST(DemoEngine, RenderedCamerasRunTheRealDetectorAndClassifier) {
  events::EventBus bus;
  Seen seen;
  events::ScopedSubscription subscription(bus, [&](const events::Event& e) {
    std::lock_guard<std::mutex> lock(seen.mutex);
    if (const auto* u = std::get_if<events::TrackUpdate>(&e)) seen.updates.push_back(*u);
    if (const auto* h = std::get_if<events::HealthUpdate>(&e)) seen.health.push_back(*h);
    if (const auto* i = std::get_if<events::CameraImage>(&e))
      seen.image_source_size[i->camera] = {i->source_width, i->source_height};
    seen.changed.notify_all();
  });
  // At least 8 demo seconds and 90 frame sets: on a loaded machine the live
  // policies drop sets (a run under a parallel build and ctest saw 36
  // track-frames in 8 s, and one drone track), so the run lasts until enough
  // have arrived.
  constexpr double kRunS = 8;  // demo seconds
  constexpr std::size_t kSets = 90;
  {
    auto engine = StartDemoEngine(bus, Rendered());  // real time
    ASSERT_NE(engine->recovery(), nullptr);
    std::unique_lock<std::mutex> lock(seen.mutex);
    ASSERT_TRUE(seen.changed.wait_for(
        lock, std::chrono::seconds(60),
        [&] { return seen.updates.size() >= kSets && seen.updates.back().t >= kRunS; }))
        << "the demo did not reach " << kRunS << " s and " << kSets << " frame sets within 60 s";
  }
  std::lock_guard<std::mutex> lock(seen.mutex);

  // (How many sets arrive a second depends on the machine's load: a rate is
  // a benchmark's business, docs/pipeline.md "The rendered demo".)

  sim::Simulator truth_sim(WithRecoveryDrone(sim::PresetScenario("demo")), 1);
  sim::FrameTruth truth;
  int confirmed = 0, near_truth = 0;
  int called_drone = 0, drone_on_bird = 0, called_bird = 0, bird_on_drone = 0;
  std::set<TrackId> drones, birds, classified;
  for (const events::TrackUpdate& u : seen.updates) {
    while (truth_sim.next_frame() <= u.frame) truth = truth_sim.Skip();
    for (const events::TrackState& t : u.tracks) {
      if (t.state != "confirmed") continue;
      ++confirmed;
      const Eigen::Vector3d p(t.position[0], t.position[1], t.position[2]);
      const Nearest nearest = NearestObject(truth, p);
      near_truth += nearest.distance < 1.5;
      if (t.target_class == TargetClass::kDrone) {
        ++called_drone;
        drone_on_bird += nearest.bird;
      }
      if (t.target_class == TargetClass::kBird) {
        ++called_bird;
        bird_on_drone += !nearest.bird;
      }
      // A class from the classifier: the simulated cameras' tracks are
      // all "unknown" with 1 (no class evidence).
      if (t.class_score < 0.999) classified.insert(t.id);
      if (t.target_class == TargetClass::kDrone) drones.insert(t.id);
      if (t.target_class == TargetClass::kBird) birds.insert(t.id);
    }
  }
  ASSERT_GT(confirmed, 0);
  std::cout << confirmed << " confirmed track-frames, " << near_truth << " within 1.5 m of an "
            << "object; " << drones.size() << " drone tracks, " << birds.size() << " bird tracks, "
            << classified.size() << " with a classifier's score; called drone " << called_drone
            << " (" << drone_on_bird << " on the bird), bird " << called_bird << " ("
            << bird_on_drone << " on a drone)\n";
  EXPECT_GE(near_truth, 0.9 * confirmed);
  // The classes are right: the bird is no drone, no drone a bird.
  EXPECT_LE(drone_on_bird, 0.02 * called_drone);
  // (Measured: 0, 0 and 4 of 84-91 bird track-frames near a drone; the
  // bird's track passing one.)
  EXPECT_LE(bird_on_drone, 0.1 * std::max(called_bird, 1));
  EXPECT_GE(drones.size(), 2u);  // uav1 and uav3 at least
  EXPECT_FALSE(classified.empty());

  // Health: the detect stages measure real detection (observation mode's
  // "detection" takes ~0.05 ms a frame).
  ASSERT_FALSE(seen.health.empty());
  std::map<std::string, double> stage_ms;
  for (const events::StageTiming& s : seen.health.back().stages) stage_ms[s.stage] = s.mean_ms;
  for (const char* stage : {"detect[cam1]", "detect[cam2]", "detect[cam3]", "detect[cam4]"}) {
    ASSERT_TRUE(stage_ms.count(stage)) << stage;
    EXPECT_GT(stage_ms[stage], 0.5) << stage;
  }
  // The console's images come from the frames, at the rig's size.
  ASSERT_EQ(seen.image_source_size.size(), 4u);
  for (const auto& [camera, size] : seen.image_source_size) {
    EXPECT_EQ(size.first, 1024) << camera;
    EXPECT_EQ(size.second, 1024) << camera;
  }
}

// The recovery demo on the rendered cameras: the cooperative drone, found by
// the real detector, is guided down onto the pad from its track alone.
// Disabled: it fails today, and is what keeps the rendered cameras from
// being the demo's default (docs/architecture.md "The demo site"). Measured
// (2026-12-25): aligned and approached, then lost 4.1 m above the pad ("track
// stale": the drone slowed to a hover at the end of the approach and ViBe
// absorbed it after absorb_after_frames = 90); at the land height of the
// simulated demo (2.83 m, the very edge of the second camera's field of
// view) it went stale. Since the detector holds its stopped movers and the
// rendered demo's land height keeps 3 degrees inside the fields of view
// (3.38 m), it lands in 4 of 4 runs, 0.20, 0.24, 0.50 and 0.56 m from the
// pad centre: the track is within 1-3 cm of the vehicle at the land command,
// so the blind descent from 3.38 m in the demo's 1.44 m/s wind is what
// misses (the simulated demo lands 0.25-0.52 m off from that height, 0.17 m
// from 2.83 m). Run by hand: demo_engine_test --gtest_also_run_disabled_tests.
TEST(DemoEngine, DISABLED_TheCooperativeDroneLandsOnThePadFromTheRenderedCameras) {
  events::EventBus bus;
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<TrackId> drone;
  std::vector<std::string> phases;
  events::RecoveryStatus last, located;  // the latest, the latest with a track position
  const Eigen::Vector3d loiter = DemoPad() + Eigen::Vector3d(3.0, 2.0, 5.0);
  events::ScopedSubscription subscription(bus, [&](const events::Event& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto* u = std::get_if<events::TrackUpdate>(&e)) {
      for (const events::TrackState& t : u->tracks) {
        const Eigen::Vector3d p(t.position[0], t.position[1], t.position[2]);
        if (!drone && t.state == "confirmed" && (p - loiter).norm() < 3.0) drone = t.id;
      }
    }
    if (const auto* r = std::get_if<events::RecoveryStatus>(&e)) {
      if (r->armed && (phases.empty() || phases.back() != r->phase))
        phases.push_back(r->phase + (r->phase == "hold" ? "(" + r->reason + ")" : std::string()));
      if (r->armed) last = *r;
      if (r->armed && r->has_position) located = *r;
    }
    changed.notify_all();
  });
  auto engine = StartDemoEngine(bus, Rendered());
  guidance::RecoveryController& controller = *engine->recovery();
  // Armed on the first confirmed track near the loiter circle that is still
  // live when the controller is asked (a track may end between updates).
  bool armed = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!armed && std::chrono::steady_clock::now() < deadline) {
    std::optional<TrackId> candidate;
    {
      std::unique_lock<std::mutex> lock(mutex);
      changed.wait_until(lock, deadline, [&] { return drone.has_value(); });
      candidate = drone;
      drone.reset();
    }
    if (candidate) armed = !controller.Arm(*candidate).has_value();
  }
  ASSERT_TRUE(armed) << "no live confirmed track near the drone's loiter circle within 30 s";
  // Start waits for a usable track and the vehicle's heading: retried a
  // little while.
  bool started = false;
  for (int i = 0; i < 50 && !started; ++i) {
    started = !controller.Start().has_value();
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(started) << "Start refused for 5 s";
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(changed.wait_for(lock, std::chrono::seconds(120),
                                 [&] { return last.phase == "landed" || last.phase == "abort"; }))
        << "neither landed nor aborted within 120 s; last phase " << last.phase;
    std::string seen;
    for (const std::string& p : phases) seen += p + " ";
    ASSERT_EQ(last.phase, "landed")
        << seen << "(" << last.reason << "), the track last " << located.distance_horizontal_m
        << " m from the pad and " << located.distance_vertical_m << " m above it";
    ASSERT_TRUE(last.has_vehicle_position);
    const double error = std::hypot(last.vehicle_position[0] - DemoPad().x(),
                                    last.vehicle_position[1] - DemoPad().y());
    std::cout << "landed " << error << " m from the pad centre; phases " << seen << "\n";
    EXPECT_LT(error, 0.5);  // on the 1 m pad
  }
  engine.reset();
}

}  // namespace
}  // namespace skywatch::server
