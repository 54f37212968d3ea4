#include "engine/geometry/epipolar.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace skywatch {
namespace {

Camera Fisheye() {
  return Camera(CameraModelId::kKannalaBrandt, 1024, 1024,
                {366.0, 366.0, 511.5, 511.5, 0.01, -0.002, 0.0, 0.0, 0.0}, 160.0);
}

TEST(Epipolar, BearingCovarianceMatchesPixelAngleAtCentreAndIsTangent) {
  const Camera cam = Fisheye();
  const auto cov = BearingCovariance(cam, Eigen::Vector3d(0, 0, 1), 0.5);
  ASSERT_TRUE(cov.has_value());
  const double angle = 0.5 / 366.0;
  EXPECT_NEAR((*cov)(0, 0), angle * angle, 1e-3 * angle * angle);
  EXPECT_NEAR((*cov)(1, 1), angle * angle, 1e-3 * angle * angle);
  EXPECT_NEAR((*cov)(2, 2), 0.0, 1e-15);
  const Eigen::Vector3d b = Eigen::Vector3d(1, 0.3, 0.2).normalized();
  const auto cov_off = BearingCovariance(cam, b, 0.5);
  ASSERT_TRUE(cov_off.has_value());
  EXPECT_NEAR((*cov_off * b).norm(), 0.0, 1e-15);
}

TEST(Epipolar, ZeroForMeetingRaysAndChiSquareUnderNoise) {
  const Camera cam = Fisheye();
  const Eigen::Vector3d ca(0, 0, 0), cb(20, 5, 0);
  const Eigen::Vector3d x(15, 40, 60);
  const Eigen::Vector3d ba = (x - ca).normalized(), bb = (x - cb).normalized();
  const Eigen::Matrix3d cov_a = *BearingCovariance(cam, ba, 0.5);
  const Eigen::Matrix3d cov_b = *BearingCovariance(cam, bb, 0.5);
  const EpipolarError exact = AngularEpipolarError(ca, ba, cov_a, cb, bb, cov_b);
  EXPECT_NEAR(exact.symmetric, 0.0, 1e-12);
  EXPECT_TRUE(exact.InFront());
  EXPECT_NEAR(exact.depth_a, (x - ca).norm(), 1e-6);
  EXPECT_NEAR(exact.depth_b, (x - cb).norm(), 1e-6);

  // Pixel noise -> chi2 has mean ~1 (1 dof).
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  double mean_chi2 = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    auto noisy = [&](const Eigen::Vector3d& b) {
      const Eigen::Vector2d uv = *cam.ImgFromCam(b) + Eigen::Vector2d(noise(rng), noise(rng));
      return *cam.CamFromImg(uv);
    };
    mean_chi2 += AngularEpipolarError(ca, noisy(ba), cov_a, cb, noisy(bb), cov_b).chi2;
  }
  EXPECT_NEAR(mean_chi2 / n, 1.0, 0.08);

  // A bearing rotated out of the epipolar plane by 1 degree.
  const Eigen::Vector3d normal = (cb - ca).cross(ba).normalized();
  const Eigen::Vector3d off = (bb + std::tan(M_PI / 180) * normal).normalized();
  const EpipolarError e = AngularEpipolarError(ca, ba, cov_a, cb, off, cov_b);
  EXPECT_NEAR(e.angle_b, M_PI / 180, 1e-9);
  EXPECT_GT(e.angle_a, 0.0);
  EXPECT_GT(e.chi2, 50.0);  // > 7 sigma: far outside any gate
  // Rays that meet behind camera a.
  EXPECT_FALSE(AngularEpipolarError(ca, -ba, cov_a, cb, -bb, cov_b).InFront());
}

TEST(Epipolar, Chi2AloneIsTheFullTestsChi2BitForBit) {
  const Camera cam = Fisheye();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d ca(0, 0, 0), cb(20, 5, -1);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d ba = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng)).normalized();
    const Eigen::Vector3d bb = Eigen::Vector3d(u(rng), u(rng), 1.0 + u(rng)).normalized();
    const Eigen::Matrix3d cov_a = BearingCovariance(cam, ba, 0.5).value_or(Eigen::Matrix3d::Zero());
    const Eigen::Matrix3d cov_b = BearingCovariance(cam, bb, 1.5).value_or(Eigen::Matrix3d::Zero());
    const double full = AngularEpipolarError(ca, ba, cov_a, cb, bb, cov_b).chi2;
    const double alone = EpipolarChi2(ca, ba, cov_a, cb, bb, cov_b);
    EXPECT_EQ(alone, full) << i;  // exactly: the localiser's gate depends on it
  }
  EXPECT_EQ(EpipolarChi2(ca, Eigen::Vector3d::UnitZ(), Eigen::Matrix3d::Zero(), cb,
                         Eigen::Vector3d::UnitZ(), Eigen::Matrix3d::Zero()),
            std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace skywatch
