#include "engine/planning/suggestion.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "engine/sim/presets.h"
#include "engine/sim/scenario.h"

namespace skywatch::planning {
namespace {

// Median bound over the cells `before` covers, on its grid, with `cameras`.
double MedianOverCellsCoveredBefore(const Plan& before, const std::vector<PlannedCamera>& cameras) {
  std::vector<double> values;
  for (const AltitudeSlice& slice : before.slices) {
    const AltitudeSlice after = MakeSlice(cameras, before.grid, slice.altitude_m, before.options);
    for (std::size_t k = 0; k < slice.bound_rms_m.size(); ++k) {
      if (!slice.bound_rms_m[k]) continue;
      EXPECT_TRUE(after.bound_rms_m[k]);
      values.push_back(after.bound_rms_m[k].value_or(0.0));
    }
  }
  return Summarise(values).median;
}

// The demo layout (four cameras within 17 m) at the default altitudes
// 5/20/50/100 m over 200 m: one more camera, where the search puts it,
// shrinks the median bound by more than 60 % (68 % measured: 0.728 -> 0.231
// m, at the corner of the 200 m square, the longest baseline); the numbers it reports
// are those of an independent plan of the five-camera rig, and it beats
// the obvious guess (a fifth camera in the middle of the four, untilted).
TEST(Suggestion, OneMoreCameraShrinksTheDemoLayoutsMedianBound) {
  Rig rig = sim::PresetScenario("demo").rig;
  const auto cameras = PlannedCameras(rig);
  PlanOptions options;
  options.grid = 50;
  const Plan plan = MakePlan(cameras, options);
  const auto s = SuggestCamera(cameras, plan, SuggestionOptions());
  ASSERT_TRUE(s);
  std::printf(
      "suggested camera at (%.1f, %.1f, %.2f) tilt %.0f azimuth %.0f: median %.3f -> %.3f m"
      " (%.1f %%), %d layouts\n",
      s->position.x(), s->position.y(), s->position.z(), s->tilt_deg, s->tilt_azimuth_deg,
      s->median_before_m, s->median_after_m, 100 * (1 - s->median_after_m / s->median_before_m),
      s->layouts_evaluated);
  for (const auto& a : s->altitudes)
    std::printf("  %5.0f m: %.3f -> %.3f m, covered %.3f -> %.3f\n", a.altitude_m,
                a.median_before_m, a.median_after_m, a.covered_before, a.covered_after);
  std::vector<double> before_values;
  for (const AltitudeSlice& slice : plan.slices) {
    const auto v = CoveredValues(slice.bound_rms_m);
    before_values.insert(before_values.end(), v.begin(), v.end());
  }
  EXPECT_DOUBLE_EQ(s->median_before_m, Summarise(before_values).median);

  RigCamera extra = rig.cameras[0];
  extra.id = "cam5";
  extra.world_from_cam =
      Rigid3d{sim::LookUpRotation(s->tilt_deg, s->tilt_azimuth_deg, 0), s->position};
  rig.cameras.push_back(extra);
  const double after = MedianOverCellsCoveredBefore(plan, PlannedCameras(rig));
  EXPECT_NEAR(after, s->median_after_m, 1e-9);
  EXPECT_LT(s->median_after_m, 0.4 * s->median_before_m);  // measured 0.317

  std::vector<PlannedCamera> guess = cameras;
  guess.push_back(MakePlannedCamera(
      cameras[0].camera, Rigid3d{Eigen::Matrix3d::Identity(), Eigen::Vector3d(8.5, 8.25, 0.375)}));
  const double guessed = MedianOverCellsCoveredBefore(plan, guess);
  std::printf("a fifth camera in the middle: %.3f m\n", guessed);
  EXPECT_LT(s->median_after_m, guessed);
  for (const auto& a : s->altitudes) EXPECT_GE(a.covered_after, a.covered_before);
}

TEST(Suggestion, NothingCoveredIsNoSuggestion) {
  const auto cameras = PlannedCameras(sim::PresetScenario("demo").rig);
  PlanOptions options;
  options.grid = 4;
  options.altitudes_m = {-50};  // below the upward-looking cameras
  const Plan plan = MakePlan(cameras, options);
  EXPECT_FALSE(SuggestCamera(cameras, plan, SuggestionOptions()));
}

}  // namespace
}  // namespace skywatch::planning
