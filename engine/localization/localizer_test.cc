// Acceptance of association + localisation on synthetic scenes (issue 5):
// the test computes the Cramer-Rao bound itself, from numerical Jacobians of
// the camera projection, independently of the localiser's covariance.
#include "engine/localization/localizer.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cstdio>
#include <random>

#include "engine/geometry/assignment.h"
#include "engine/localization/testing/synthetic_scene.h"

namespace skywatch {
namespace {

using testing::MakeFisheyeRig;
using testing::MakeFrame;
using testing::SyntheticRigOptions;
using testing::SyntheticSceneOptions;

// Fisher information of a world point from the given views: sum J^T J /
// sigma^2, J = d pixel / d point by central differences.
Eigen::Matrix3d FisherInformation(const Rig& rig, const std::vector<int>& views,
                                  const Eigen::Vector3d& x, double sigma) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  for (int c : views) {
    const RigCamera& cam = rig.cameras[c];
    const Rigid3d cam_from_world = cam.world_from_cam->Inverse();
    Eigen::Matrix<double, 2, 3> j;
    const double h = 1e-5 * std::max(1.0, (x - cam.world_from_cam->translation).norm());
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[k] = h;
      const auto plus = cam.camera.ImgFromCam(cam_from_world * (x + d));
      const auto minus = cam.camera.ImgFromCam(cam_from_world * (x - d));
      EXPECT_TRUE(plus && minus);
      j.col(k) = (*plus - *minus) / (2 * h);
    }
    info += j.transpose() * j / (sigma * sigma);
  }
  return info;
}

struct Metrics {
  double squared_error = 0, crb = 0, nees = 0;
  int matched = 0, eligible = 0, false_points = 0, frames = 0;
  double Ratio() const { return std::sqrt(squared_error / crb); }
  double MeanNees() const { return nees / matched; }
  double Recall() const { return static_cast<double>(matched) / eligible; }
  double FalsePerFrame() const { return static_cast<double>(false_points) / frames; }
};

Metrics Evaluate(const Rig& rig, const SyntheticSceneOptions& scene, int frames,
                 std::uint64_t seed) {
  LocalizerOptions options;
  options.pixel_sigma_px = scene.pixel_sigma_px;
  const Localizer localizer(rig, options);
  std::mt19937_64 rng(seed);
  Metrics m;
  const double kGate = 25.0;  // Mahalanobis^2 under the CRB, 3 dof: p ~ 1.5e-5
  for (int f = 0; f < frames; ++f) {
    const auto frame = MakeFrame(rig, scene, &rng);
    const auto points = localizer.Localize(frame.candidates);
    std::vector<int> eligible;
    std::vector<Eigen::Matrix3d> info;
    for (std::size_t t = 0; t < frame.targets.size(); ++t) {
      if (frame.detected_in[t].size() < 2) continue;
      eligible.push_back(static_cast<int>(t));
      info.push_back(
          FisherInformation(rig, frame.detected_in[t], frame.targets[t], scene.pixel_sigma_px));
    }
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(points.size(), eligible.size(),
                                                     std::numeric_limits<double>::infinity());
    for (std::size_t p = 0; p < points.size(); ++p) {
      for (std::size_t e = 0; e < eligible.size(); ++e) {
        const Eigen::Vector3d d = points[p].position_in_world - frame.targets[eligible[e]];
        const double d2 = d.dot(info[e] * d);
        if (d2 < kGate) cost(p, e) = d2;
      }
    }
    const AssignmentResult a = SolveAssignment(cost, kGate / 2, kGate / 2);
    for (std::size_t p = 0; p < points.size(); ++p) {
      const int e = a.row_to_col[p];
      if (e < 0) {
        if (getenv("LOC_DEBUG")) {
          std::printf("false point n=%d:", points[p].NumViews());
          for (const auto& v : points[p].views)
            std::printf(" c%d:s%d", v.camera_index,
                        frame.sources[v.camera_index][v.candidate_index]);
          std::printf("  z=%.1f rms=%.2f\n", points[p].position_in_world.z(),
                      points[p].reproj_rms_px);
        }
        ++m.false_points;
        continue;
      }
      const Eigen::Vector3d d = points[p].position_in_world - frame.targets[eligible[e]];
      m.squared_error += d.squaredNorm();
      m.crb += info[e].inverse().trace();
      m.nees += d.dot(points[p].covariance.inverse() * d);
      ++m.matched;
    }
    m.eligible += static_cast<int>(eligible.size());
    ++m.frames;
  }
  return m;
}

void Print(const char* name, const Metrics& m) {
  std::printf(
      "[%s] RMSE/CRB %.3f  NEES %.3f  recall %.3f  false/frame %.3f  (%d points, %d frames)\n",
      name, m.Ratio(), m.MeanNees(), m.Recall(), m.FalsePerFrame(), m.matched, m.frames);
}

class LocalizerAcceptance : public ::testing::TestWithParam<int> {};

TEST_P(LocalizerAcceptance, ReachesTheCramerRaoBoundWithoutGhosts) {
  const int num_cameras = GetParam();
  SyntheticRigOptions rig_options;
  rig_options.num_cameras = num_cameras;
  const Rig rig = MakeFisheyeRig(rig_options, 100 + num_cameras);
  SyntheticSceneOptions scene;  // 1-10 targets, 0.5 px, 10 % misses, clutter, bird
  const Metrics m = Evaluate(rig, scene, 250, 7 + num_cameras);
  Print(("cameras=" + std::to_string(num_cameras)).c_str(), m);
  ASSERT_GT(m.matched, 800);
  EXPECT_LE(m.Ratio(), 1.10);
  EXPECT_GE(m.MeanNees(), 2.5);
  EXPECT_LE(m.MeanNees(), 3.5);
  EXPECT_GE(m.Recall(), 0.90);
  EXPECT_LE(m.FalsePerFrame(), 0.1);
}

INSTANTIATE_TEST_SUITE_P(Cameras, LocalizerAcceptance, ::testing::Values(2, 3, 4, 8));

TEST(Localizer, LowElevationTargetsStayNearTheBound) {
  SyntheticRigOptions rig_options;
  rig_options.num_cameras = 4;
  rig_options.fov_deg = 185.0;  // sees below 5 degrees above the horizon
  const Rig rig = MakeFisheyeRig(rig_options, 77);
  SyntheticSceneOptions scene;
  scene.min_elevation_deg = 5.0;
  scene.max_elevation_deg = 7.0;
  scene.min_distance_m = 30.0;
  scene.max_distance_m = 100.0;
  const Metrics m = Evaluate(rig, scene, 250, 99);
  Print("elevation 5-7 deg", m);
  ASSERT_GT(m.matched, 800);
  EXPECT_LE(m.Ratio(), 1.20);
  EXPECT_GE(m.Recall(), 0.90);
  EXPECT_LE(m.FalsePerFrame(), 0.1);
}

TEST(Localizer, FalseTargetChecksRejectPointsOutsideTheAirspace) {
  SyntheticRigOptions rig_options;
  rig_options.num_cameras = 3;
  const Rig rig = MakeFisheyeRig(rig_options, 5);
  std::mt19937_64 rng(1);
  SyntheticSceneOptions scene;
  scene.min_targets = scene.max_targets = 6;
  scene.clutter_per_camera = 0;
  scene.bird = false;
  scene.miss_probability = 0.0;
  const auto frame = MakeFrame(rig, scene, &rng);
  LocalizerOptions options;
  const auto all = Localizer(rig, options).Localize(frame.candidates);
  int seen = 0;
  for (const auto& d : frame.detected_in) seen += d.size() >= 2;
  EXPECT_EQ(static_cast<int>(all.size()), seen);
  // A ceiling below every target removes them all; a ground above them too.
  options.airspace_max.z() = 3.0;  // targets are >= 4.5 m up
  EXPECT_TRUE(Localizer(rig, options).Localize(frame.candidates).empty());
  options = LocalizerOptions();
  options.ground_z = 500.0;
  EXPECT_TRUE(Localizer(rig, options).Localize(frame.candidates).empty());
  options = LocalizerOptions();
  options.max_range_m = 5.0;
  EXPECT_TRUE(Localizer(rig, options).Localize(frame.candidates).empty());
  // Each candidate is used at most once.
  for (const auto& p : all) EXPECT_EQ(p.NumViews(), static_cast<int>(p.views.size()));
  std::set<std::pair<int, int>> views;
  for (const auto& p : all)
    for (const auto& v : p.views)
      EXPECT_TRUE(views.insert({v.camera_index, v.candidate_index}).second);
}

// Two tracked UAVs `separation_m` apart at 35 m (0.5 m: about 14 mrad from
// every camera): camera 0 sees them as one blob whose centre is `fraction`
// of the way from the first to the second (with a box of `box_px` when
// positive), cameras 1 and 2 see both. Returns the points.
std::vector<LocalizedPoint> LocalizeMergedPair(const LocalizerOptions& options,
                                               std::vector<Eigen::Vector3d>* uavs,
                                               double separation_m = 0.5, double fraction = 0.25,
                                               double box_px = 0.0) {
  SyntheticRigOptions ro;
  ro.num_cameras = 3;
  const Rig rig = MakeFisheyeRig(ro, 3);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const RigCamera& cam : rig.cameras) centre += cam.world_from_cam->translation / 3.0;
  *uavs = {centre + Eigen::Vector3d(-0.5 * separation_m, 0.0, 35.0),
           centre + Eigen::Vector3d(0.5 * separation_m, 0.0, 35.0)};
  FrameCandidates frame;
  frame.pixels.resize(3);
  frame.rows.resize(3);
  for (int c = 0; c < 3; ++c) {
    const RigCamera& cam = rig.cameras[c];
    const Rigid3d cam_from_world = cam.world_from_cam->Inverse();
    std::vector<Eigen::Vector2d> px;
    for (const Eigen::Vector3d& x : *uavs) px.push_back(*cam.camera.ImgFromCam(cam_from_world * x));
    if (c == 0) {
      frame.pixels[c] = {px[0] + fraction * (px[1] - px[0])};
      if (box_px > 0) {
        Observation2d row;
        row.x = frame.pixels[c][0].x();
        row.y = frame.pixels[c][0].y();
        row.w = row.h = box_px;
        frame.rows[c] = {row};
      }
    } else {
      frame.pixels[c] = px;
    }
  }
  std::vector<PredictedTarget> predictions;
  for (const Eigen::Vector3d& x : *uavs) {
    PredictedTarget t;
    t.position_in_world = x + Eigen::Vector3d(0.02, -0.02, 0.03);
    t.covariance = Eigen::Matrix3d::Identity() * 0.1 * 0.1;
    predictions.push_back(t);
  }
  return Localizer(rig, options).Localize(frame, predictions);
}

TEST(Localizer, AMergedBlobOfTwoPredictedUavsIsLeftOutOfTheirPoints) {
  std::vector<Eigen::Vector3d> uavs;
  const auto points = LocalizeMergedPair(LocalizerOptions{}, &uavs);
  ASSERT_EQ(points.size(), 2u);
  for (const Eigen::Vector3d& x : uavs) {
    double nearest = 1e9;
    for (const LocalizedPoint& p : points)
      nearest = std::min(nearest, (p.position_in_world - x).norm());
    EXPECT_LT(nearest, 0.02);
  }
  for (const LocalizedPoint& p : points)
    for (const auto& v : p.views) EXPECT_NE(v.camera_index, 0);

  // Without the rule a point takes the blob and is drawn towards the other UAV.
  LocalizerOptions off;
  off.merged_blob_radius_rad = 0.0;
  double worst = 0.0;
  bool blob_used = false;
  for (const LocalizedPoint& p : LocalizeMergedPair(off, &uavs)) {
    double nearest = 1e9;
    for (const Eigen::Vector3d& x : uavs)
      nearest = std::min(nearest, (p.position_in_world - x).norm());
    worst = std::max(worst, nearest);
    for (const auto& v : p.views) blob_used = blob_used || v.camera_index == 0;
  }
  EXPECT_TRUE(blob_used);
  EXPECT_GT(worst, 0.05);  // measured 0.136 m
  std::printf("merged blob in a point: %.3f m off its UAV\n", worst);
}

// The first merged frame of a near-collision (docs/tracking.md, seed 1 of
// the family): the UAVs 1.8 m apart (about 50 mrad, beyond the 40 mrad merge
// radius), camera 0's blob of both 0.15 of the way from the first, its box
// 20 px (the pair; a UAV alone is 4-10 px). The blob's half size widens the
// radius: it is in no point. Without a box it is taken as the first UAV's
// view and draws that point towards the other.
TEST(Localizer, ABlobAsLargeAsThePairIsLeftOutBeyondTheMergeRadius) {
  std::vector<Eigen::Vector3d> uavs;
  const auto points = LocalizeMergedPair(LocalizerOptions{}, &uavs, 1.8, 0.15, 20.0);
  ASSERT_EQ(points.size(), 2u);
  for (const LocalizedPoint& p : points) {
    for (const auto& v : p.views) EXPECT_NE(v.camera_index, 0);
    double nearest = 1e9;
    for (const Eigen::Vector3d& x : uavs)
      nearest = std::min(nearest, (p.position_in_world - x).norm());
    EXPECT_LT(nearest, 0.02);
  }
  bool blob_used = false;
  for (const LocalizedPoint& p : LocalizeMergedPair(LocalizerOptions{}, &uavs, 1.8, 0.15, 0.0))
    for (const auto& v : p.views) blob_used = blob_used || v.camera_index == 0;
  EXPECT_TRUE(blob_used);
}

// Each point carries min(1, f_a f_b / f0^2) of the two highest online
// false-candidate rates among its cameras (the negative-evidence test's
// factor), which the tracker scales its false-point probability by: 1 at
// start-up and in clutter, below 1 in a clean scene.
TEST(Localizer, PointsCarryTheClutterScaleOfTheirCameras) {
  SyntheticRigOptions rig_options;
  rig_options.num_cameras = 3;
  const Rig rig = MakeFisheyeRig(rig_options, 31);
  auto run = [&](int clutter, bool estimate, double* last_mean) {
    SyntheticSceneOptions scene;
    scene.min_targets = 2;
    scene.max_targets = 4;
    scene.clutter_per_camera = clutter;
    scene.bird = false;
    LocalizerOptions options;
    options.estimate_false_candidate_rate = estimate;
    const Localizer localizer(rig, options);
    std::mt19937_64 rng(5);
    double sum = 0.0;
    int n = 0;
    for (int f = 0; f < 80; ++f) {
      const std::vector<double> rates = localizer.FalseCandidateRates();
      const auto points = localizer.Localize(MakeFrame(rig, scene, &rng).candidates);
      for (const LocalizedPoint& p : points) {
        std::vector<double> r;
        for (const auto& v : p.views) r.push_back(rates[v.camera_index]);
        std::sort(r.rbegin(), r.rend());
        const double f0 = options.false_candidate_rate;
        EXPECT_NEAR(p.clutter_scale, std::min(1.0, r[0] * r[1] / (f0 * f0)), 1e-12);
        if (f == 0) {
          EXPECT_EQ(p.clutter_scale, 1.0);  // the prior: as without the estimate
        }
        if (f >= 60) {
          sum += p.clutter_scale;
          ++n;
        }
      }
    }
    ASSERT_GT(n, 20);
    *last_mean = sum / n;
  };
  double clean = 0, cluttered = 0, fixed = 0;
  run(0, true, &clean);
  run(2, true, &cluttered);
  run(0, false, &fixed);
  std::printf("mean clutter_scale: clean %.4f, 2 clutter a camera %.4f\n", clean, cluttered);
  EXPECT_LT(clean, 0.3);
  EXPECT_EQ(cluttered, 1.0);
  EXPECT_EQ(fixed, 1.0);
}

TEST(Localizer, OptionsAndInputsAreChecked) {
  LocalizerOptions o;
  o.pixel_sigma_px = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o = LocalizerOptions();
  o.airspace_min.x() = 5;
  o.airspace_max.x() = 1;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  Rig rig = MakeFisheyeRig(SyntheticRigOptions(), 3);
  EXPECT_THROW(Localizer(rig).Localize(FrameCandidates{}), std::invalid_argument);
  rig.cameras[1].world_from_cam.reset();
  EXPECT_THROW(Localizer{rig}, std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
