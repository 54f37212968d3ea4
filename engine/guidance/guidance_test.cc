#include "engine/guidance/guidance.h"

#include <gtest/gtest.h>

#include "engine/guidance/frames.h"

namespace skywatch::guidance {
namespace {

TEST(Frames, BodyWorldRoundTripAndAxes) {
  // Facing world +y (yaw 90 deg): forward is +y, right is +x, down is -z.
  const Eigen::Vector3d b = BodyFromWorldVelocity({1, 2, 3}, M_PI / 2);
  EXPECT_NEAR(b.x(), 2, 1e-12);
  EXPECT_NEAR(b.y(), 1, 1e-12);
  EXPECT_NEAR(b.z(), -3, 1e-12);
  for (double psi : {-2.0, -0.3, 0.0, 1.1, 3.0}) {
    const Eigen::Vector3d v(0.3, -1.2, 0.7);
    EXPECT_LT((WorldFromBodyVelocity(BodyFromWorldVelocity(v, psi), psi) - v).norm(), 1e-12);
  }
}

TEST(Frames, YawFromCompassMatchesTheSeedsConvention) {
  // World +y points north. A body x pointing north (heading 0) is along
  // world +y: yaw 90 deg. Heading 90 (east) with world +y north: yaw 0.
  EXPECT_NEAR(YawFromCompass(0.0, 0.0), M_PI / 2, 1e-12);
  EXPECT_NEAR(YawFromCompass(M_PI / 2, 0.0), 0.0, 1e-12);
  // The seed aligns body x with world -y: heading = world_y_heading + 180.
  const double world_y = 0.7;
  EXPECT_NEAR(std::abs(WrapAngle(YawFromCompass(world_y + M_PI, world_y) + M_PI / 2)), 0.0, 1e-12);
}

GuidanceInput Tracked(TimeNs now, const Eigen::Vector3d& p) {
  GuidanceInput in;
  in.now = now;
  in.has_track = true;
  in.track_time = now;
  in.position = p;
  in.position_covariance = Eigen::Matrix3d::Identity() * 0.01 * 0.01;
  in.yaw_rad = -M_PI / 2;  // already aligned
  in.last_heartbeat = now;
  return in;
}

TEST(Guidance, StagesInOrderAndLimits) {
  GuidanceOptions o;
  o.land_height_m = 1.0;
  GuidanceState s;
  Eigen::Vector3d p(6, -3, 4);
  double yaw = 0.4;  // not aligned yet
  std::vector<Phase> seen;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3000; ++i) {
    const TimeNs now = SecondsToNs(0.04 * (i + 1));
    GuidanceInput in = Tracked(now, p);
    in.velocity = v;
    in.yaw_rad = yaw;
    in.operator_start = true;
    const auto step = Step(s, in, o);
    EXPECT_LE(std::abs(step.command.yaw_rate_rps), o.max_yaw_rate_rps + 1e-12);
    yaw -= step.command.yaw_rate_rps * 0.04;  // FRD yaw rate is clockwise
    s = step.state;
    if (seen.empty() || seen.back() != s.phase) seen.push_back(s.phase);
    EXPECT_LE(step.command.velocity_world.norm(), o.max_speed_mps + 1e-12);
    if (s.phase == Phase::kApproach) {
      EXPECT_NEAR(step.command.velocity_world.z(), 0.0, 1e-9);  // constant height
    }
    v = step.command.velocity_world;  // an ideal vehicle
    p += v * 0.04;
    if (s.phase == Phase::kLand) break;
  }
  const std::vector<Phase> expected = {Phase::kAlign, Phase::kApproach, Phase::kDescend,
                                       Phase::kLand};
  EXPECT_EQ(seen, expected);
  EXPECT_LT(p.head<2>().norm(), 0.07);
  EXPECT_NEAR(p.z(), 1.0, 0.05);
}

TEST(Guidance, BlindDescentDriftIsEstimatedAndAimedUpwind) {
  // A vehicle that follows commands but drifts at 3 cm/s (what its own loop
  // leaves of the wind). After the land command nothing corrects it: it
  // drifts for land_height / blind_descent_speed seconds. Without the
  // disturbance estimate it would touch down about d/k + d T = 10 cm off.
  GuidanceOptions o;
  o.land_height_m = 1.0;
  o.blind_descent_speed_mps = 0.5;
  const Eigen::Vector3d drift(0.03, -0.015, 0);
  GuidanceState s;
  s.phase = Phase::kDescend;
  Eigen::Vector3d p(0.02, 0.01, 3.0), v = drift;
  TimeNs now = SecondsToNs(1.0);
  s.last_step = now;
  for (int i = 0; i < 3000 && s.phase == Phase::kDescend; ++i) {
    now += SecondsToNs(0.04);
    GuidanceInput in = Tracked(now, p);
    in.velocity = v;
    const auto step = Step(s, in, o);
    s = step.state;
    EXPECT_TRUE(step.command.touchdown_valid);
    v = step.command.velocity_world + drift;
    p += v * 0.04;
  }
  ASSERT_EQ(s.phase, Phase::kLand) << s.reason;
  EXPECT_NEAR((s.disturbance - drift.head<2>()).norm(), 0.0, 0.005);
  EXPECT_NEAR(p.z(), 1.0, 0.05);
  p += drift * (o.land_height_m / o.blind_descent_speed_mps);  // the blind descent
  EXPECT_LT(p.head<2>().norm(), 0.03);
}

TEST(Guidance, LandWaitsForAGoodTouchdownPrediction) {
  // At the land height, moving sideways at 0.2 m/s: the predicted touchdown
  // is off the pad, so guidance stops and waits instead of landing.
  GuidanceOptions o;
  o.land_height_m = 1.0;
  GuidanceState s;
  s.phase = Phase::kDescend;
  s.last_step = SecondsToNs(1.0);
  GuidanceInput in = Tracked(SecondsToNs(1.04), Eigen::Vector3d(0, 0, 0.99));
  in.velocity = Eigen::Vector3d(0.2, 0, 0);
  auto step = Step(s, in, o);
  EXPECT_EQ(step.state.phase, Phase::kDescend);
  EXPECT_TRUE(step.state.settling);
  EXPECT_GT(step.command.predicted_touchdown.x(), 0.1);
  EXPECT_GE(step.command.velocity_world.z(), -1e-9);  // no further descent
  // Still, it lands after the settle timeout rather than hovering forever.
  s = step.state;
  in.now = SecondsToNs(1.04 + o.land_settle_timeout_s + 0.1);
  in.track_time = in.now;
  in.last_heartbeat = in.now;
  step = Step(s, in, o);
  EXPECT_EQ(step.state.phase, Phase::kLand);
  EXPECT_NE(step.state.reason.find("timeout"), std::string::npos);
}

TEST(Guidance, LostTrackHoldsThenAborts) {
  GuidanceOptions o;
  GuidanceState s;
  s.phase = Phase::kDescend;
  s.last_step = SecondsToNs(1.0);
  GuidanceInput in = Tracked(SecondsToNs(1.04), {0, 0, 3});
  in.track_time = SecondsToNs(0.5);  // stale
  auto step = Step(s, in, o);
  EXPECT_EQ(step.state.phase, Phase::kHold);
  EXPECT_EQ(step.command.velocity_world.norm(), 0.0);
  // Still lost past the hold timeout -> abort, still hovering.
  in.now = SecondsToNs(1.04 + o.hold_timeout_s + 0.1);
  step = Step(step.state, in, o);
  EXPECT_EQ(step.state.phase, Phase::kAbort);
  EXPECT_EQ(step.command.velocity_world.norm(), 0.0);
  EXPECT_TRUE(step.command.send_setpoint);
}

TEST(Guidance, HoldResumesWhenTrackReturns) {
  GuidanceOptions o;
  GuidanceState s;
  s.phase = Phase::kApproach;
  GuidanceInput in = Tracked(SecondsToNs(1.0), {3, 0, 3});
  in.has_track = false;
  auto step = Step(s, in, o);
  ASSERT_EQ(step.state.phase, Phase::kHold);
  in = Tracked(SecondsToNs(1.2), {3, 0, 3});
  step = Step(step.state, in, o);
  EXPECT_EQ(step.state.phase, Phase::kApproach);
}

TEST(Guidance, UncertainTrackHolds) {
  GuidanceOptions o;
  GuidanceState s;
  s.phase = Phase::kDescend;
  GuidanceInput in = Tracked(SecondsToNs(1.0), {0, 0, 3});
  in.position_covariance = Eigen::Matrix3d::Identity() * 0.5 * 0.5;
  EXPECT_EQ(Step(s, in, o).state.phase, Phase::kHold);
}

TEST(Guidance, OperatorAbortLinkLossAndGeofence) {
  GuidanceOptions o;
  for (Phase p : {Phase::kAlign, Phase::kApproach, Phase::kDescend, Phase::kHold}) {
    GuidanceState s;
    s.phase = p;
    GuidanceInput in = Tracked(SecondsToNs(5.0), {1, 1, 3});
    in.operator_abort = true;
    const auto step = Step(s, in, o);
    EXPECT_EQ(step.state.phase, Phase::kAbort) << PhaseName(p);
    EXPECT_EQ(step.command.velocity_world.norm(), 0.0);
  }
  GuidanceState s;
  s.phase = Phase::kApproach;
  GuidanceInput in = Tracked(SecondsToNs(10.0), {1, 1, 3});
  in.last_heartbeat = SecondsToNs(5.0);
  EXPECT_EQ(Step(s, in, o).state.phase, Phase::kAbort);
  in = Tracked(SecondsToNs(10.0), {80, 1, 3});
  EXPECT_EQ(Step(s, in, o).state.phase, Phase::kAbort);
}

TEST(Guidance, CannotStartWithoutTrack) {
  GuidanceOptions o;
  GuidanceInput in = Tracked(SecondsToNs(1.0), {1, 1, 3});
  in.has_track = false;
  in.operator_start = true;
  const auto step = Step(GuidanceState{}, in, o);
  EXPECT_EQ(step.state.phase, Phase::kIdle);
  EXPECT_NE(step.state.reason.find("cannot start"), std::string::npos);
}

TEST(Guidance, OptionsCheck) {
  GuidanceOptions o;
  o.cruise_speed_mps = 5.0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  GuidanceOptions p;
  p.descent_speed_mps = -1;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch::guidance
