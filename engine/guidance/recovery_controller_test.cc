#include "engine/guidance/recovery_controller.h"

#include <gtest/gtest.h>

#include <iostream>
#include <vector>

#include "engine/guidance/sim_vehicle.h"

namespace skywatch::guidance {
namespace {

// Forwards to the simulated vehicle and records every command.
class RecordingLink : public VehicleLink {
 public:
  explicit RecordingLink(SimulatedVehicle& vehicle) : vehicle_(vehicle) {}
  void Send(TimeNs now, const GuidanceCommand& command) override {
    commands.push_back(command);
    vehicle_.Send(now, command);
  }
  VehicleTelemetry Telemetry() override {
    VehicleTelemetry t = vehicle_.Telemetry();
    if (!heading) t.has_heading = false;
    return t;
  }
  std::string Name() const override { return "recording"; }
  std::vector<GuidanceCommand> commands;
  bool heading = true;

 private:
  SimulatedVehicle& vehicle_;
};

// The vehicle flies; every 1/15 s (the demo's frame rate) its true position
// becomes track 7 (a stand-in for the pipeline; the closed loop through real
// localisation is recovery_sim_test's and the server's demo test).
struct Loop {
  Loop() : vehicle(VehicleOptions()), link(vehicle) {
    RecoveryControllerOptions o;
    o.pad = Eigen::Vector3d(1, 2, 0);
    o.world_y_heading_rad = 0.3;
    controller = std::make_unique<RecoveryController>(bus, link, o);
    subscription.emplace(bus, [this](const events::Event& e) {
      if (const auto* s = std::get_if<events::RecoveryStatus>(&e)) statuses.push_back(*s);
    });
  }
  static SimulatedVehicleOptions VehicleOptions() {
    SimulatedVehicleOptions v;
    v.loiter_centre = Eigen::Vector3d(5, -1, 4);
    v.world_y_heading_rad = 0.3;
    v.start_yaw_rad = 0.5;
    v.wind_mps = Eigen::Vector3d(2, 1, 0);
    return v;
  }
  // One frame; `seen`: the cameras see the vehicle.
  void Frame(bool seen = true) {
    t += 1.0 / 15;
    const Eigen::Vector3d p = vehicle.Advance(SecondsToNs(t));
    events::TrackUpdate u;
    u.t = t;
    // Unseen, the tracker reports the track coasting (its prediction) for
    // 0.5 s (TrackerOptions::report_coast_s), then not at all.
    if (seen) last_seen = t;
    if (t - last_seen <= 0.5 && !vehicle.State().landed) {
      events::TrackState s;
      s.id = 7;
      s.t = t;
      s.position = {p.x(), p.y(), p.z()};
      const Eigen::Vector3d v = vehicle.State().ground_velocity;
      s.velocity = {v.x(), v.y(), v.z()};
      s.covariance = {1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
      s.state = seen ? "confirmed" : "coasting";
      u.tracks.push_back(s);
    }
    bus.Publish(u);
  }
  void Frames(double seconds, bool seen = true) {
    for (double end = t + seconds; t < end;) Frame(seen);
  }
  std::string Phase() const { return controller->Status().phase; }
  // Runs until the phase is `phase` (or `max_s` passes).
  bool RunUntil(const std::string& phase, double max_s) {
    for (double end = t + max_s; t < end;) {
      Frame();
      if (Phase() == phase) return true;
    }
    return false;
  }

  events::EventBus bus;
  SimulatedVehicle vehicle;
  RecordingLink link;
  std::unique_ptr<RecoveryController> controller;
  std::vector<events::RecoveryStatus> statuses;
  std::optional<events::ScopedSubscription> subscription;
  double t = 0;
  double last_seen = 0;
};

TEST(RecoveryController, ArmStartAndThePhasesToTouchdownOnThePad) {
  Loop loop;
  loop.Frames(2.0);  // loitering, not armed: nothing commanded
  EXPECT_TRUE(loop.link.commands.empty());
  EXPECT_FALSE(loop.vehicle.Guided());
  EXPECT_FALSE(loop.controller->Status().armed);

  EXPECT_EQ(loop.controller->Start()->error, "not armed: arm a track first");
  const auto missing = loop.controller->Arm(99);
  ASSERT_TRUE(missing);
  EXPECT_TRUE(missing->not_found);
  ASSERT_FALSE(loop.controller->Arm(7));
  events::RecoveryStatus armed = loop.controller->Status();
  EXPECT_TRUE(armed.armed);
  EXPECT_EQ(armed.track_id, 7u);
  EXPECT_EQ(armed.phase, "idle");
  EXPECT_TRUE(armed.track_usable);
  // Distance to the pad from the track (the loiter circle: 5 m up... 4 m up).
  const double dx = armed.position[0] - 1, dy = armed.position[1] - 2;
  EXPECT_NEAR(armed.distance_horizontal_m, std::hypot(dx, dy), 1e-9);
  EXPECT_NEAR(armed.distance_vertical_m, armed.position[2], 1e-9);
  EXPECT_NEAR(armed.distance_vertical_m, 4.0, 0.3);

  loop.Frames(1.0);  // armed but not started: still its own loiter
  EXPECT_FALSE(loop.vehicle.Guided());
  ASSERT_FALSE(loop.controller->Start());
  const double started = loop.t;
  ASSERT_TRUE(loop.RunUntil("landed", 90.0)) << loop.controller->Status().reason;
  EXPECT_TRUE(loop.vehicle.Guided());
  EXPECT_TRUE(loop.controller->Status().land_sent);

  // The statuses on the bus went through the phases in order.
  std::vector<std::string> phases;
  for (const auto& s : loop.statuses)
    if (phases.empty() || phases.back() != s.phase) phases.push_back(s.phase);
  const std::vector<std::string> expected = {"idle",    "align", "approach",
                                             "descend", "land",  "landed"};
  EXPECT_EQ(phases, expected);
  const UavState end = loop.vehicle.State();
  EXPECT_TRUE(end.landed);
  const double error = (end.position - Eigen::Vector3d(1, 2, 0)).head<2>().norm();
  std::cout << "landed " << error << " m from the pad, " << loop.t - started << " s after start, "
            << loop.link.commands.size() << " commands\n";
  EXPECT_LT(error, 0.25);
  // Arming again while guiding is refused; after the landing it is allowed
  // (the track is gone: the vehicle is on the ground, unseen).
  EXPECT_TRUE(loop.controller->Arm(7)->not_found);
}

TEST(RecoveryController, AbortAtAnyMomentHoversAtOnce) {
  for (const std::string phase : {"align", "approach", "descend"}) {
    Loop loop;
    loop.Frames(1.0);
    ASSERT_FALSE(loop.controller->Arm(7));
    ASSERT_FALSE(loop.controller->Start());
    ASSERT_TRUE(loop.RunUntil(phase, 60.0)) << phase;
    loop.Frames(0.5);
    const std::size_t before = loop.link.commands.size();
    loop.controller->Abort();
    // The hover set-point went out with the abort, not at the next frame.
    ASSERT_EQ(loop.link.commands.size(), before + 1);
    const GuidanceCommand& hover = loop.link.commands.back();
    EXPECT_EQ(hover.phase, Phase::kAbort);
    EXPECT_TRUE(hover.send_setpoint);
    EXPECT_EQ(hover.velocity_world.norm(), 0.0);
    EXPECT_EQ(loop.Phase(), "abort");
    EXPECT_EQ(loop.controller->Status().reason, "operator abort");
    loop.Frames(3.0);
    EXPECT_EQ(loop.Phase(), "abort");
    for (std::size_t i = before; i < loop.link.commands.size(); ++i)
      EXPECT_EQ(loop.link.commands[i].velocity_world.norm(), 0.0);
    EXPECT_LT(loop.vehicle.State().velocity.norm(), 0.05) << phase;  // hovering
    EXPECT_FALSE(loop.vehicle.State().landed);
    // A second abort disarms; the vehicle keeps hovering (then its loiter).
    loop.controller->Abort();
    EXPECT_FALSE(loop.controller->Status().armed);
    EXPECT_EQ(loop.Phase(), "idle");
  }
}

TEST(RecoveryController, LostTrackHoldsThenAbortsNeverDescends) {
  Loop loop;
  loop.Frames(1.0);
  ASSERT_FALSE(loop.controller->Arm(7));
  ASSERT_FALSE(loop.controller->Start());
  ASSERT_TRUE(loop.RunUntil("descend", 60.0));
  loop.Frames(1.0);
  const std::size_t before = loop.link.commands.size();
  const double lost_at = loop.t;
  bool held = false;
  double abort_at = -1;
  while (loop.t < lost_at + 5.0) {
    loop.Frame(/*seen=*/false);
    const auto s = loop.controller->Status();
    if (s.phase == "hold") {
      held = true;
      EXPECT_EQ(s.reason, "track stale");
      EXPECT_FALSE(s.track_usable);
    }
    if (s.phase == "abort" && abort_at < 0) {
      abort_at = loop.t;
      EXPECT_EQ(s.reason.rfind("track lost during hold", 0), 0u) << s.reason;
    }
  }
  EXPECT_TRUE(held);
  // Hold after max_track_age_s (0.3 s), abort hold_timeout_s (2 s) later.
  EXPECT_NEAR(abort_at - lost_at, 2.3, 0.15);
  for (std::size_t i = before; i < loop.link.commands.size(); ++i)
    EXPECT_GE(loop.link.commands[i].velocity_world.z(), -0.25 - 1e-9);
  for (std::size_t i = before + 6; i < loop.link.commands.size(); ++i)
    EXPECT_EQ(loop.link.commands[i].velocity_world.norm(), 0.0) << i - before;
  EXPECT_FALSE(loop.vehicle.State().landed);
}

TEST(RecoveryController, RefusesToStartWithoutAHeadingOrWhileGuiding) {
  Loop loop;
  loop.Frames(1.0);
  ASSERT_FALSE(loop.controller->Arm(7));
  loop.link.heading = false;
  loop.Frame();
  const auto refused = loop.controller->Start();
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->error, "the vehicle reports no heading (recording)");
  loop.link.heading = true;
  loop.Frame();
  ASSERT_FALSE(loop.controller->Start());
  loop.Frames(0.5);
  EXPECT_EQ(loop.Phase(), "align");
  const auto busy = loop.controller->Arm(7);
  ASSERT_TRUE(busy);
  EXPECT_FALSE(busy->not_found);
  EXPECT_EQ(busy->error, "guidance is running (phase align): abort first");
  EXPECT_EQ(loop.controller->Start()->error, "cannot start in phase align");
}

}  // namespace
}  // namespace skywatch::guidance
