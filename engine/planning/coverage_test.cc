// The planner's bound and views against independent measurements (issue 26):
// a Monte Carlo of the actual localiser on noisy projections, the
// simulator's own visibility, finite differences of the projection.
#include "engine/planning/coverage.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/core/error.h"
#include "engine/localization/frame_candidates.h"
#include "engine/localization/localizer.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch::planning {
namespace {

Rig DemoRig() { return sim::PresetScenario("demo").rig; }

TEST(Coverage, JacobianIsTheProjectionsDerivative) {
  const auto cameras = PlannedCameras(DemoRig());
  const Eigen::Vector3d point(30, -20, 25);
  for (const PlannedCamera& c : cameras) {
    const auto view = ViewOf(c, point);
    ASSERT_TRUE(view);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = 1e-4;
      const auto plus = c.camera.ImgFromCam(c.cam_from_world * (point + d));
      const auto minus = c.camera.ImgFromCam(c.cam_from_world * (point - d));
      ASSERT_TRUE(plus && minus);
      const Eigen::Vector2d numeric = (*plus - *minus) / 2e-4;
      EXPECT_NEAR((numeric - view->jacobian.col(k)).norm(), 0.0, 1e-5 * numeric.norm() + 1e-6);
    }
  }
}

TEST(Coverage, OneViewOrACameraWithoutPoseIsBlindOrRefused) {
  Rig rig = DemoRig();
  const auto cameras = PlannedCameras(rig);
  const std::vector<PlannedCamera> one = {cameras[0]};
  const PointCoverage c = CoverageAt(one, Eigen::Vector3d(0, 0, 30), 0.5);
  EXPECT_EQ(c.views, 1);
  EXPECT_FALSE(c.bound);
  rig.cameras[2].world_from_cam.reset();
  try {
    PlannedCameras(rig);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam3"), std::string::npos) << e.what();
  }
}

// A few hundred points over the demo layout's covered area at 10-100 m, 25
// noisy frames each (the localiser's own 0.5 px noise, every seeing camera
// detecting it): the localiser's RMS error matches the bound's RMS, and the
// variance along the worst axis the worst-axis bound, within 10 %.
TEST(Coverage, BoundMatchesAMonteCarloOfTheLocalizer) {
  const Rig rig = DemoRig();
  const auto cameras = PlannedCameras(rig);
  const double sigma = 0.5;
  LocalizerOptions options;
  options.pixel_sigma_px = sigma;
  const Localizer localizer(rig, options);
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> xy(-60.0, 80.0), height(10.0, 100.0);
  std::normal_distribution<double> noise(0.0, sigma);
  struct Band {
    double sum_error2 = 0, sum_trace = 0, sum_worst_error2 = 0, sum_worst2 = 0;
    int samples = 0;
  };
  Band low, high;  // below / above 40 m
  int points = 0, frames = 0, lost = 0, two_view_points = 0;
  constexpr int kTrials = 25;
  while (points < 300) {
    const Eigen::Vector3d truth(xy(rng), xy(rng), height(rng));
    const PointCoverage coverage = CoverageAt(cameras, truth, sigma);
    if (!coverage.bound) continue;
    ++points;
    two_view_points += coverage.views == 2;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(coverage.bound->covariance);
    const Eigen::Vector3d worst_axis = eig.eigenvectors().col(2);
    Band& band = truth.z() < 40 ? low : high;
    for (int trial = 0; trial < kTrials; ++trial) {
      FrameCandidates frame;
      frame.frame = frames;
      frame.time = SecondsToNs(frames / 15.0);
      frame.pixels.resize(cameras.size());
      ++frames;
      for (int c : coverage.cameras) {
        const Eigen::Vector2d pixel = ViewOf(cameras[c], truth)->pixel;
        frame.pixels[c].push_back(pixel + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      const auto located = localizer.Localize(frame);
      if (located.size() != 1) {
        ++lost;
        continue;
      }
      const Eigen::Vector3d error = located[0].position_in_world - truth;
      band.sum_error2 += error.squaredNorm();
      band.sum_trace += coverage.bound->rms_m * coverage.bound->rms_m;
      band.sum_worst_error2 += std::pow(error.dot(worst_axis), 2);
      band.sum_worst2 += std::pow(coverage.bound->worst_axis_m, 2);
      ++band.samples;
    }
  }
  EXPECT_LT(lost, frames / 100) << "the localiser returned no point in " << lost << " frames";
  EXPECT_GT(two_view_points, 5) << "the sample should reach the edge of the coverage";
  for (const Band* band : {&low, &high}) {
    ASSERT_GT(band->samples, 1000);
    const double rms_ratio = std::sqrt(band->sum_error2 / band->sum_trace);
    const double worst_ratio = std::sqrt(band->sum_worst_error2 / band->sum_worst2);
    std::printf("Monte Carlo / bound: %d samples, RMS %.3f, worst axis %.3f\n", band->samples,
                rms_ratio, worst_ratio);
    EXPECT_NEAR(rms_ratio, 1.0, 0.1);
    EXPECT_NEAR(worst_ratio, 1.0, 0.1);
  }
}

// The demo scenario plus a UAV that flies out of the layout's coverage and
// low: at every frame the planner's views of each UAV are the cameras the
// simulator shows it in, so its blind zone (< 2 views) is the simulator's.
TEST(Coverage, ViewsAndBlindZonesMatchTheSimulator) {
  auto doc = nlohmann::json::parse(sim::PresetJson("demo"));
  doc["uavs"].push_back({{"id", "far"},
                         {"wheelbase_mm", 650},
                         {"path",
                          {{"type", "waypoints"},
                           {"points", {{0, 0, 3}, {400, 0, 4}, {350, 300, 80}, {-300, 100, 2}}},
                           {"speed_mps", 18},
                           {"loop", true}}}});
  const sim::Scenario scenario = sim::ScenarioFromJson(doc.dump(), "demo+far");
  std::vector<sim::FrameTruth> truth;
  sim::GenerateObservations(scenario, 3, &truth);
  const auto cameras = PlannedCameras(scenario.rig);
  int samples = 0, blind_sim = 0, blind_planner = 0, agree = 0, partial = 0;
  for (const sim::FrameTruth& frame : truth) {
    for (const sim::ObjectTruth& uav : frame.uavs) {
      int sim_views = 0;
      for (const sim::CameraTruth& c : uav.cameras) sim_views += c.visible;
      const PointCoverage coverage = CoverageAt(cameras, uav.state.position, 0.5);
      ++samples;
      agree += coverage.views == sim_views;
      partial += sim_views > 0 && sim_views < static_cast<int>(cameras.size());
      blind_sim += sim_views < 2;
      blind_planner += !coverage.bound;
      EXPECT_EQ(sim_views < 2, !coverage.bound)
          << uav.state.id << " frame " << frame.frame << " views " << sim_views;
    }
  }
  EXPECT_EQ(agree, samples);
  EXPECT_EQ(blind_planner, blind_sim);
  EXPECT_GT(blind_sim, 50) << "the far UAV must leave the coverage";
  EXPECT_GT(partial, 50) << "and be seen by some cameras only";
  std::printf("%d UAV positions, %d blind, %d seen by some cameras only\n", samples, blind_sim,
              partial);
}

// The simulator's demo preset in observation mode (its 0.3 px noise, its
// clutter and bird, no misses: the bound assumes every camera that sees a
// UAV reports it) through the localiser, frame by frame: the 3D errors of
// the points at the UAVs agree with the bound at the true positions.
TEST(Coverage, SimulatorPerFrameErrorsAgreeWithTheBound) {
  sim::Scenario scenario = sim::PresetScenario("demo");
  scenario.observations.miss_probability = 0;
  std::vector<sim::FrameTruth> truth;
  const auto rows = sim::GenerateObservations(scenario, 5, &truth);
  const double sigma = scenario.observations.noise_sigma_px;
  LocalizerOptions options;
  options.pixel_sigma_px = sigma;
  const Localizer localizer(scenario.rig, options);
  const auto cameras = PlannedCameras(scenario.rig);
  std::map<FrameIndex, const sim::FrameTruth*> truth_of;
  for (const auto& t : truth) truth_of[t.frame] = &t;
  double sum_error2 = 0, sum_bound2 = 0;
  int matched = 0, uav_frames = 0;
  for (const FrameCandidates& frame : GroupByFrame(rows, scenario.rig, "demo")) {
    const sim::FrameTruth& t = *truth_of.at(frame.frame);
    const auto points = localizer.Localize(frame);
    for (const sim::ObjectTruth& uav : t.uavs) {
      const PointCoverage coverage = CoverageAt(cameras, uav.state.position, sigma);
      if (!coverage.bound) continue;
      ++uav_frames;
      // The point at this UAV: within 5 bound RMS (0.02-0.2 m here; the
      // UAVs are metres apart).
      for (const LocalizedPoint& p : points) {
        const double error2 = (p.position_in_world - uav.state.position).squaredNorm();
        if (error2 > std::pow(5 * coverage.bound->rms_m, 2)) continue;
        sum_error2 += error2;
        sum_bound2 += std::pow(coverage.bound->rms_m, 2);
        ++matched;
        break;
      }
    }
  }
  const double ratio = std::sqrt(sum_error2 / sum_bound2);
  std::printf("demo preset: %d of %d UAV frames located, RMS error / bound %.3f\n", matched,
              uav_frames, ratio);
  EXPECT_GT(matched, 0.95 * uav_frames);
  EXPECT_NEAR(ratio, 1.0, 0.1);
}

}  // namespace
}  // namespace skywatch::planning
