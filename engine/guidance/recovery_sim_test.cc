// Closed-loop recovery through the real localisation and tracking path.
#include "engine/guidance/recovery_sim.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace skywatch::guidance {
namespace {

TEST(RecoverySim, BlindZoneOfTheDefaultRig) {
  const Rig rig = DefaultRecoveryRig();
  const double h = BlindZoneHeight(rig, Eigen::Vector3d::Zero());
  // Cameras 5.66 m from the pad with a 160-degree field: tan(10 deg) * 5.66.
  EXPECT_NEAR(h, 5.657 * std::tan(10.0 * M_PI / 180), 0.02);
  // Seen 3 degrees inside the field of view: 13 degrees above the horizon.
  EXPECT_NEAR(BlindZoneHeight(rig, Eigen::Vector3d::Zero(), 3.0 * M_PI / 180),
              5.657 * std::tan(13.0 * M_PI / 180), 0.02);
}

TEST(RecoverySim, LandsOnThePad) {
  const Rig rig = DefaultRecoveryRig();
  RecoveryTrialOptions o;
  std::vector<double> errors;
  for (int seed = 1; seed <= 12; ++seed) {
    const auto r = RunRecoveryTrial(rig, o, seed);
    EXPECT_TRUE(r.on_pad) << "seed " << seed << " phase " << PhaseName(r.final_phase) << " "
                          << r.final_reason;
    EXPECT_FALSE(r.descended_without_track);
    EXPECT_LE(r.max_command_speed_mps, o.guidance.max_speed_mps + 1e-9);
    errors.push_back(r.landing_error_m);
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LE(errors[errors.size() / 2], 0.10);
}

TEST(RecoverySim, AbortLeavesTheUavHovering) {
  const Rig rig = DefaultRecoveryRig();
  for (double at : {0.5, 4.0, 9.0}) {
    RecoveryTrialOptions o;
    o.abort_at_s = at;
    const auto r = RunRecoveryTrial(rig, o, 3);
    EXPECT_EQ(r.final_phase, Phase::kAbort) << at;
    EXPECT_FALSE(r.landed);
    EXPECT_GE(r.hover_speed_after_abort_mps, 0.0);
    EXPECT_LT(r.hover_speed_after_abort_mps, 0.15) << at;
  }
}

TEST(RecoverySim, LostTrackHoldsThenAbortsNeverDescendsBlind) {
  const Rig rig = DefaultRecoveryRig();
  for (double at : {1.0, 6.0}) {
    RecoveryTrialOptions o;
    o.blind_from_s = at;
    const auto r = RunRecoveryTrial(rig, o, 5);
    EXPECT_EQ(r.final_phase, Phase::kAbort) << at;
    EXPECT_NE(r.final_reason.find("track lost"), std::string::npos) << r.final_reason;
    EXPECT_FALSE(r.descended_without_track);
    EXPECT_FALSE(r.landed);
  }
}

}  // namespace
}  // namespace skywatch::guidance
