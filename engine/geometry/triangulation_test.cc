#include "engine/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>

namespace skywatch {
namespace {

// Equidistant-like fisheye, 1024 x 1024, ~180 degrees, mild distortion.
Camera Fisheye() {
  return Camera(CameraModelId::kKannalaBrandt, 1024, 1024,
                {326.0, 326.0, 511.5, 511.5, 0.01, -0.002, 0.0, 0.0, 0.0}, 180.0);
}

// Camera at `center` looking along `axis` (world).
Rigid3d LookAlong(const Eigen::Vector3d& center, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d z = axis.normalized();
  const Eigen::Vector3d helper =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = helper.cross(z).normalized();
  Rigid3d pose;
  pose.rotation.col(0) = x;
  pose.rotation.col(1) = z.cross(x);
  pose.rotation.col(2) = z;
  pose.translation = center;
  return pose;
}

struct Scene {
  Camera camera = Fisheye();
  std::vector<Rigid3d> poses;
};

Scene ThreeCameras() {
  Scene s;
  s.poses = {LookAlong({0, 0, 0}, {0, 0, 1}), LookAlong({25, 0, 1}, {0.1, 0, 1}),
             LookAlong({5, 30, 0.5}, {0, -0.1, 1})};
  return s;
}

// Pixels with noise of standard deviation `noise_px`; each view reports
// sigma_px = 0.5.
std::vector<PixelObservation> Observe(const Scene& s, const Eigen::Vector3d& x, double noise_px,
                                      std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, std::max(noise_px, 1e-300));
  std::vector<PixelObservation> views;
  for (const auto& pose : s.poses) {
    const auto uv = s.camera.ImgFromCam(pose.Inverse() * x);
    EXPECT_TRUE(uv.has_value());
    PixelObservation v;
    v.camera = &s.camera;
    v.world_from_cam = pose;
    v.pixel = *uv;
    if (noise_px > 0) v.pixel += Eigen::Vector2d(noise(*rng), noise(*rng));
    v.sigma_px = 0.5;
    views.push_back(v);
  }
  return views;
}

TEST(Triangulation, ExactPointsIncludingPast90DegreesField) {
  const Scene s = ThreeCameras();
  std::mt19937 rng(1);
  // Overhead, and near the horizon (field angle > 85 degrees for camera 0).
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d(10, 8, 60), Eigen::Vector3d(-150, 20, 6), Eigen::Vector3d(40, -60, 2)}) {
    const auto views = Observe(s, x, 0.0, &rng);
    const auto p = TriangulatePoint(views);
    ASSERT_TRUE(p.has_value()) << x.transpose();
    EXPECT_LT((p->position_in_world - x).norm(), 1e-6 * x.norm());
    EXPECT_LT(p->reproj_rms_px, 1e-6);
  }
}

TEST(Triangulation, LinearBearingsAndFailures) {
  std::vector<Eigen::Vector3d> centers = {{0, 0, 0}, {10, 0, 0}};
  const Eigen::Vector3d x(3, 4, 50);
  std::vector<Eigen::Vector3d> bearings = {x - centers[0], (x - centers[1]) * 3.0};
  const auto p = TriangulateBearings(centers, bearings);
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - x).norm(), 1e-9);
  // Behind the cameras.
  EXPECT_FALSE(TriangulateBearings(centers, {-bearings[0], -bearings[1]}).has_value());
  // Parallel rays.
  EXPECT_FALSE(TriangulateBearings(centers, {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1)})
                   .has_value());
  EXPECT_FALSE(TriangulateBearings({centers[0]}, {bearings[0]}).has_value());
}

// The reported covariance must match the actual scatter (NEES ~ 3) and the
// ML estimate must reach the Cramer-Rao bound (its own covariance at truth).
TEST(Triangulation, CovarianceIsConsistentWithPixelNoise) {
  const Scene s = ThreeCameras();
  std::mt19937 rng(42);
  const double sigma = 0.5;
  const Eigen::Vector3d x(30, -20, 70);
  const auto truth = RefinePoint(Observe(s, x, 0.0, &rng), x);
  ASSERT_TRUE(truth.has_value());
  const double crb = truth->covariance.trace();
  double nees = 0.0, se = 0.0, chi2 = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const auto p = TriangulatePoint(Observe(s, x, sigma, &rng));
    ASSERT_TRUE(p.has_value());
    const Eigen::Vector3d e = p->position_in_world - x;
    nees += e.dot(p->covariance.inverse() * e);
    se += e.squaredNorm();
    chi2 += p->chi2;
  }
  EXPECT_NEAR(nees / n, 3.0, 0.25);
  EXPECT_NEAR(std::sqrt(se / n / crb), 1.0, 0.06);
  EXPECT_NEAR(chi2 / n, 2 * 3 - 3, 0.25);  // 2n - 3 dof
}

TEST(Triangulation, RefineRejectsBadInput) {
  const Scene s = ThreeCameras();
  std::mt19937 rng(3);
  auto views = Observe(s, Eigen::Vector3d(1, 2, 40), 0.5, &rng);
  EXPECT_FALSE(RefinePoint({views[0]}, Eigen::Vector3d(1, 2, 40)).has_value());
  views[1].camera = nullptr;
  EXPECT_FALSE(TriangulatePoint(views).has_value());
  TriangulationOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

TEST(Triangulation, ChiSquareQuantile) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841, 0.01);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 1), 10.83, 0.03);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 3), 11.34, 0.1);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 13), 34.53, 0.3);
  EXPECT_THROW(ChiSquareQuantile(1.0, 2), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
