#include "engine/planning/plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/error.h"
#include "engine/sim/presets.h"

namespace skywatch::planning {
namespace {

constexpr double kF = 500.0;

// Two pinholes looking straight up, `baseline` apart along x.
std::vector<PlannedCamera> StereoPair(double baseline) {
  const Camera pinhole(CameraModelId::kPinhole, 1000, 1000, {kF, kF, 499.5, 499.5});
  std::vector<PlannedCamera> cameras;
  for (double x : {-0.5 * baseline, 0.5 * baseline}) {
    Rigid3d pose;
    pose.translation = Eigen::Vector3d(x, 0, 0);
    cameras.push_back(MakePlannedCamera(pinhole, pose));
  }
  return cameras;
}

// Above the middle of a stereo pair at height h: var x = var y =
// h^2 sigma^2 / (2 f^2), var z = 2 h^4 sigma^2 / (f^2 b^2) (the textbook
// stereo depth error), the rest zero.
TEST(Plan, BoundOfAStereoPairIsTheTextbookOne) {
  const double b = 10, h = 40, sigma = 0.7;
  const PointCoverage c = CoverageAt(StereoPair(b), Eigen::Vector3d(0, 0, h), sigma);
  ASSERT_EQ(c.views, 2);
  ASSERT_TRUE(c.bound);
  const double var_xy = h * h * sigma * sigma / (2 * kF * kF);
  const double var_z = 2 * std::pow(h, 4) * sigma * sigma / (kF * kF * b * b);
  EXPECT_NEAR(c.bound->covariance(0, 0), var_xy, 1e-9 * var_xy);
  EXPECT_NEAR(c.bound->covariance(1, 1), var_xy, 1e-9 * var_xy);
  EXPECT_NEAR(c.bound->covariance(2, 2), var_z, 1e-9 * var_z);
  EXPECT_NEAR(c.bound->rms_m, std::sqrt(2 * var_xy + var_z), 1e-9);
  EXPECT_NEAR(c.bound->worst_axis_m, std::sqrt(var_z), 1e-9);
}

TEST(Plan, DetectionRangeOfAPinholeIsSizeTimesFocalOverPixels) {
  const Camera pinhole(CameraModelId::kPinhole, 1000, 1000, {kF, kF, 499.5, 499.5}, 90.0);
  const TargetSpec target{0.5, 4.0};
  const DetectionRange range = DetectionRangeOf(pinhole, target);
  EXPECT_NEAR(range.on_axis_m, 0.5 * kF / 4.0, 1e-9);
  // Off axis by theta a pinhole magnifies a target at unit range by
  // 1/cos^2 radially and 1/cos across: sqrt(s1 s2) = f / cos^1.5.
  const double c = std::cos(M_PI / 4);
  EXPECT_NEAR(range.field_edge_m, 0.5 * kF / 4.0 * std::sqrt(1 / (c * c * c)), 1e-3);
  EXPECT_NEAR(range.edge_field_angle_deg, 45.0, 1e-6);
  // A 120-degree field on a 1000 px sensor: the image ends at atan(500 / f)
  // = 45 degrees along x, first.
  const Camera wide(CameraModelId::kPinhole, 1000, 1000, {kF, kF, 499.5, 499.5}, 120.0);
  EXPECT_NEAR(DetectionRangeOf(wide, target).edge_field_angle_deg, 45.0, 0.01);
  // Pixels on target scale with 1/range.
  const auto view = ViewOf(StereoPair(10)[0], Eigen::Vector3d(-5, 0, 25));
  ASSERT_TRUE(view);
  EXPECT_NEAR(PixelsOnTarget(*view, 0.5), 0.5 * kF / 25, 1e-9);
}

TEST(Plan, SlicesAreTheCoverageOfTheirCells) {
  const Rig rig = sim::PresetScenario("demo").rig;
  const auto cameras = PlannedCameras(rig);
  PlanOptions options;
  options.grid = 20;
  options.extent_m = 400;
  options.altitudes_m = {5, 60};
  const Plan plan = MakePlan(cameras, options);
  ASSERT_EQ(plan.slices.size(), 2u);
  EXPECT_NEAR(plan.grid.x_min, (0 + 15 + 2 + 17) / 4.0 - 200, 1e-9);
  EXPECT_NEAR(plan.grid.step_m, 20, 1e-12);
  for (const AltitudeSlice& slice : plan.slices) {
    int blind = 0;
    for (int j = 0; j < 20; ++j) {
      for (int i = 0; i < 20; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * 20 + i;
        const PointCoverage c = CoverageAt(cameras, plan.grid.PointAt(j, i, slice.altitude_m), 0.5);
        EXPECT_EQ(slice.views[k], c.views);
        EXPECT_LE(slice.detectable_views[k], c.views);
        ASSERT_EQ(slice.bound_rms_m[k].has_value(), c.bound.has_value());
        if (c.bound) {
          EXPECT_DOUBLE_EQ(*slice.bound_rms_m[k], c.bound->rms_m);
        }
        blind += !c.bound;
      }
    }
    EXPECT_DOUBLE_EQ(slice.blind_fraction, blind / 400.0);
    EXPECT_EQ(slice.rms.count, 400 - blind);
  }
  // 400 m square at 5 m: the 160-degree lenses see ~28 m out, most cells are
  // blind; at 60 m they see ~340 m out, most are covered.
  EXPECT_GT(plan.slices[0].blind_fraction, 0.9);
  EXPECT_LT(plan.slices[1].blind_fraction, 0.5);
  EXPECT_LT(plan.slices[0].rms.median, plan.slices[1].rms.median);
}

TEST(Plan, SummaryStatistics) {
  const Summary s = Summarise({5, 1, 3, 2, 4});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.p90, 4.6);
  EXPECT_EQ(Summarise({}).count, 0);
}

TEST(Plan, BadOptionsAreInputErrors) {
  const auto cameras = StereoPair(10);
  for (auto bad :
       {+[](PlanOptions* o) { o->grid = 0; }, +[](PlanOptions* o) { o->grid = -3; },
        +[](PlanOptions* o) { o->altitudes_m.clear(); },
        +[](PlanOptions* o) {
          o->altitudes_m = {10, NAN};
        },
        +[](PlanOptions* o) { o->extent_m = 0; }, +[](PlanOptions* o) { o->pixel_sigma_px = -1; },
        +[](PlanOptions* o) { o->target.min_pixels = 0; }}) {
    PlanOptions options;
    bad(&options);
    EXPECT_THROW(MakePlan(cameras, options), InputError);
  }
}

}  // namespace
}  // namespace skywatch::planning
