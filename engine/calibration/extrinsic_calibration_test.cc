#include "engine/calibration/extrinsic_calibration.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "engine/calibration/synthetic_flight.h"
#include "engine/core/error.h"
#include "engine/geometry/essential_matrix.h"
#include "engine/geometry/ransac.h"

namespace skywatch {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Errors {
  double max_rotation_deg = 0;
  double max_relative_position = 0;  // |c - c_true| / |c_true - c_ref|
};

Errors Compare(const Rig& truth, const Rig& estimate) {
  Errors e;
  const Eigen::Vector3d ref = truth.cameras[0].world_from_cam->translation;
  for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
    const Rigid3d& t = *truth.cameras[c].world_from_cam;
    EXPECT_TRUE(estimate.cameras[c].world_from_cam.has_value()) << c;
    if (!estimate.cameras[c].world_from_cam) continue;
    const Rigid3d& s = *estimate.cameras[c].world_from_cam;
    e.max_rotation_deg = std::max(e.max_rotation_deg, RotationAngle(t.rotation, s.rotation) / kDeg);
    if (c > 0) {
      e.max_relative_position =
          std::max(e.max_relative_position,
                   (s.translation - t.translation).norm() / (t.translation - ref).norm());
    }
  }
  return e;
}

TEST(EssentialMatrix, RecoversRelativePoseFromBearingsWithOutliers) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  const Eigen::Vector3d t = Eigen::Vector3d(1, 0.2, -0.1).normalized();
  std::vector<BearingPair> pairs;
  for (int i = 0; i < 300; ++i) {
    // Points all around camera 1, including past 90 degrees from its axis.
    const Eigen::Vector3d X = Eigen::Vector3d(g(rng), g(rng), g(rng) + 1.0).normalized() * 10.0;
    Eigen::Vector3d f1 = X.normalized();
    Eigen::Vector3d f2 = (R * X + t).normalized();
    if (i % 10 == 0) f2 = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();  // outlier
    pairs.push_back({f1, f2});
  }
  RansacOptions ro;
  ro.max_error = 1e-3;
  ro.seed = 5;
  Ransac<EssentialMatrixEstimator> ransac(ro);
  const auto report = ransac.Estimate(pairs);
  ASSERT_TRUE(report.success);
  EXPECT_GE(report.num_inliers, 270);
  std::vector<BearingPair> inl;
  for (std::size_t i = 0; i < pairs.size(); ++i)
    if (report.inlier_mask[i]) inl.push_back(pairs[i]);
  const auto pose = PoseFromEssential(report.model, inl);
  ASSERT_TRUE(pose);
  EXPECT_LT(RotationAngle(pose->rotation, R), 1e-6);
  EXPECT_LT((pose->translation - t).norm(), 1e-6);
}

// The five-point solver: one of its solutions is the true essential matrix
// (up to scale and sign) for exact correspondences, also with bearings past
// 90 degrees and points on a plane.
TEST(EssentialMatrix, FivePointContainsTheTrueSolution) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.5 * g(rng), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized())
            .toRotationMatrix();
    const Eigen::Vector3d t = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    Eigen::Matrix3d tx;
    tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    const Eigen::Matrix3d E = (tx * R).normalized();
    const bool planar = trial % 2 == 1;
    std::vector<BearingPair> pairs;
    for (int i = 0; i < 5; ++i) {
      Eigen::Vector3d X(g(rng) * 8, g(rng) * 8, planar ? 10.0 : 10.0 + 3 * g(rng));
      pairs.push_back({X.normalized(), (R * X + t).normalized()});
    }
    const auto models = EssentialMatrixEstimator().Estimate(pairs);
    ASSERT_FALSE(models.empty()) << trial;
    double best = 1e9;
    for (const Eigen::Matrix3d& M : models) {
      const Eigen::Matrix3d Mn = M.normalized();
      best = std::min({best, (Mn - E).norm(), (Mn + E).norm()});
      for (const auto& p : pairs) EXPECT_LT(EpipolarAngle(M, p.f1, p.f2), 1e-8) << trial;
    }
    EXPECT_LT(best, 1e-6) << "trial " << trial << (planar ? " (planar)" : "");
  }
}

Errors ExpectCalibrates(int num_cameras, std::uint64_t seed, double max_rot_deg, double max_rel,
                        std::uint64_t ransac_seed = 0) {
  SyntheticFlightOptions so;
  so.num_cameras = num_cameras;
  so.seed = seed;
  const SyntheticFlight flight = MakeSyntheticFlight(so);
  ExtrinsicOptions eo;
  eo.seed = ransac_seed;
  const ExtrinsicResult r =
      CalibrateExtrinsics(flight.intrinsics, flight.spots, flight.baselines, eo);
  for (const auto& c : r.cameras) {
    EXPECT_TRUE(c.calibrated) << c.id << ": " << c.status;
    EXPECT_LT(c.reproj_rms_px, 0.6) << c.id;  // 0.3 px noise -> ~0.42 px RMS of the 2D error
    EXPECT_GT(c.inliers, 0.85 * c.num_spots) << c.id;
  }
  EXPECT_TRUE(r.metric_scale);
  const Errors e = Compare(flight.truth_in_reference, r.rig);
  EXPECT_LT(e.max_rotation_deg, max_rot_deg) << num_cameras << " cameras, seed " << seed;
  EXPECT_LT(e.max_relative_position, max_rel) << num_cameras << " cameras, seed " << seed;
  std::printf(
      "%d cameras, seed %lu: max rotation error %.4f deg, max centre error %.4f %% of baseline\n",
      num_cameras, static_cast<unsigned long>(seed), e.max_rotation_deg,
      100 * e.max_relative_position);
  return e;
}

TEST(ExtrinsicCalibration, TwoCamerasWithinAcceptance) { ExpectCalibrates(2, 11, 0.02, 0.003); }
TEST(ExtrinsicCalibration, ThreeCamerasWithinAcceptance) { ExpectCalibrates(3, 12, 0.02, 0.003); }
TEST(ExtrinsicCalibration, FourCamerasWithinAcceptance) { ExpectCalibrates(4, 13, 0.02, 0.003); }
// The upper end of the supported array size (2 to 8 cameras).
TEST(ExtrinsicCalibration, EightCamerasWithinAcceptance) { ExpectCalibrates(8, 14, 0.02, 0.003); }

// 20 seeded reruns (new flight, outliers and RANSAC seed each time) must all
// converge to the acceptance tolerances.
TEST(ExtrinsicCalibration, TwentySeededRerunsAllConverge) {
  double worst_rot = 0, worst_pos = 0;
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    const Errors e = ExpectCalibrates(3, seed, 0.02, 0.003, seed);
    worst_rot = std::max(worst_rot, e.max_rotation_deg);
    worst_pos = std::max(worst_pos, e.max_relative_position);
  }
  std::printf("20 reruns: worst rotation %.4f deg, worst centre %.4f %%\n", worst_rot,
              100 * worst_pos);
}

// A lamp flown at nearly one altitude (25 m +- 0.5 m, 2 % of the depth):
// nearly planar points, where the linear eight-point solver is close to
// degenerate; the five-point RANSAC + bundle adjustment still calibrates.
// (At +- 5 cm both solvers fail: a plane seen by two cameras has two exact
// relative poses, the homography's twofold ambiguity; docs/calibration.md.)
TEST(ExtrinsicCalibration, NearPlanarFlightCalibrates) {
  for (int cams : {2, 3}) {
    SyntheticFlightOptions so;
    so.num_cameras = cams;
    so.seed = 51 + cams;
    so.min_height_m = 24.5;
    so.max_height_m = 25.5;
    const SyntheticFlight flight = MakeSyntheticFlight(so);
    const ExtrinsicResult r =
        CalibrateExtrinsics(flight.intrinsics, flight.spots, flight.baselines);
    for (const auto& c : r.cameras) EXPECT_TRUE(c.calibrated) << c.id << ": " << c.status;
    const Errors e = Compare(flight.truth_in_reference, r.rig);
    EXPECT_LT(e.max_rotation_deg, 0.02) << cams << " cameras";
    EXPECT_LT(e.max_relative_position, 0.003) << cams << " cameras";
    std::printf("near-planar, %d cameras: max rotation error %.4f deg, centre %.4f %%\n", cams,
                e.max_rotation_deg, 100 * e.max_relative_position);
  }
}

// Cameras on a line, each seeing only a piece of the sky (100 degree field of
// view): camera 1 shares no spot with camera 4, which is chained through the
// others (the scale of each link comes from spots seen by three cameras).
TEST(ExtrinsicCalibration, ChainsCamerasThatDoNotOverlapTheReference) {
  SyntheticFlightOptions so;
  so.num_cameras = 4;
  so.line_spacing_m = 15.0;
  so.fov_deg = 100.0;
  so.min_height_m = 14.0;
  so.max_height_m = 18.0;
  so.reach_m = 10.0;
  so.num_frames = 3000;
  so.seed = 21;
  const SyntheticFlight flight = MakeSyntheticFlight(so);
  // Check the premise: camera 1 and camera 4 share too few spots to be
  // linked directly (only false lights and outliers).
  std::map<FrameIndex, std::set<CameraId>> seen;
  for (const auto& s : flight.spots) seen[s.frame].insert(s.camera);
  int shared14 = 0;
  for (const auto& [f, cams] : seen) shared14 += cams.count("cam1") && cams.count("cam4");
  EXPECT_LT(shared14, ExtrinsicOptions().min_common_frames);
  const ExtrinsicResult r = CalibrateExtrinsics(flight.intrinsics, flight.spots, flight.baselines);
  for (const auto& c : r.cameras) EXPECT_TRUE(c.calibrated) << c.id << ": " << c.status;
  EXPECT_NE(r.cameras[3].linked_to, "cam1");
  const Errors e = Compare(flight.truth_in_reference, r.rig);
  // Each camera sees a small patch of sky through a 100 degree lens: far less
  // geometry than the acceptance flights, hence the looser bound.
  EXPECT_LT(e.max_rotation_deg, 0.15);
  EXPECT_LT(e.max_relative_position, 0.005);
  std::printf("chain: max rotation error %.4f deg, max centre error %.4f %%\n", e.max_rotation_deg,
              100 * e.max_relative_position);
}

// A camera without spots is reported as not calibrated; the others are.
TEST(ExtrinsicCalibration, CameraWithoutSpotsIsReportedNotFatal) {
  SyntheticFlightOptions so;
  so.num_cameras = 3;
  so.seed = 31;
  SyntheticFlight flight = MakeSyntheticFlight(so);
  std::vector<Observation2d> spots;
  for (const auto& s : flight.spots)
    if (s.camera != "cam3" || s.frame % 100 == 0) spots.push_back(s);  // cam3: 1 % of its spots
  const ExtrinsicResult r = CalibrateExtrinsics(flight.intrinsics, spots, flight.baselines);
  EXPECT_TRUE(r.cameras[0].calibrated);
  EXPECT_TRUE(r.cameras[1].calibrated);
  EXPECT_FALSE(r.cameras[2].calibrated);
  EXPECT_FALSE(r.cameras[2].status.empty());
  EXPECT_FALSE(r.rig.cameras[2].world_from_cam.has_value());
  ASSERT_TRUE(r.rig.cameras[1].world_from_cam.has_value());
  EXPECT_LT(RotationAngle(r.rig.cameras[1].world_from_cam->rotation,
                          flight.truth_in_reference.cameras[1].world_from_cam->rotation),
            0.03 * kDeg);  // two cameras only: looser than the acceptance
  // The baseline to the failed camera is reported without a calibrated value.
  ASSERT_EQ(r.baselines.size(), 2u);
  EXPECT_NEAR(r.baselines[0].calibrated_m, r.baselines[0].measured_m, 1e-6);
  EXPECT_TRUE(std::isnan(r.baselines[1].calibrated_m));
}

TEST(ExtrinsicCalibration, ReportsCoverageAndBaselines) {
  SyntheticFlightOptions so;
  so.num_cameras = 3;
  so.seed = 41;
  const SyntheticFlight flight = MakeSyntheticFlight(so);
  ExtrinsicOptions eo;
  std::vector<std::pair<std::string, double>> steps;
  eo.progress = [&](const std::string& stage, double f) { steps.emplace_back(stage, f); };
  const ExtrinsicResult r =
      CalibrateExtrinsics(flight.intrinsics, flight.spots, flight.baselines, eo);
  // Progress: every stage in order, fractions non-decreasing, ending at 1.
  ASSERT_GE(steps.size(), 6u);
  std::vector<std::string> stages;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (stages.empty() || stages.back() != steps[i].first) stages.push_back(steps[i].first);
    if (i > 0) {
      EXPECT_GE(steps[i].second, steps[i - 1].second) << steps[i].first;
    }
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"bearings", "pairwise", "bundle_adjustment", "scale",
                                              "done"}));
  EXPECT_EQ(steps.back().second, 1.0);
  EXPECT_NEAR(steps[steps.size() - 3].second, 0.5 + 0.45 * 2 / 3, 1e-12);  // last BA round
  for (const auto& c : r.cameras) {
    EXPECT_GT(c.coverage, 0.05);
    EXPECT_LE(c.coverage, 1.0);
    // 5 % gross outliers + false lights: the rejected share is about that.
    EXPECT_NEAR(static_cast<double>(c.outliers) / c.num_spots, 0.06, 0.03) << c.id;
  }
  for (std::size_t i = 0; i < r.baselines.size(); ++i) {
    EXPECT_EQ(r.baselines[i].measured_m, flight.baselines[i].distance_m);
    EXPECT_NEAR(r.baselines[i].calibrated_m, r.baselines[i].measured_m, 0.03);
  }
  EXPECT_GT(r.points.size(), 1500u);
}

TEST(ExtrinsicCalibration, BadInputThrowsInputError) {
  SyntheticFlightOptions so;
  so.num_cameras = 2;
  so.num_frames = 100;
  const SyntheticFlight flight = MakeSyntheticFlight(so);
  EXPECT_THROW(CalibrateExtrinsics(flight.intrinsics, flight.spots, {{"cam1", "camX", 3.0}}),
               InputError);
  EXPECT_THROW(CalibrateExtrinsics(flight.intrinsics, flight.spots, {{"cam1", "cam2", -1.0}}),
               InputError);
  auto spots = flight.spots;
  spots[0].camera = "nope";
  EXPECT_THROW(CalibrateExtrinsics(flight.intrinsics, spots, flight.baselines), InputError);
  Rig one = flight.intrinsics;
  one.cameras.resize(1);
  EXPECT_THROW(CalibrateExtrinsics(one, {}, {}), InputError);
}

}  // namespace
}  // namespace skywatch
