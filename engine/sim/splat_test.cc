#include "engine/sim/splat.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/sim/rng.h"

namespace skywatch::sim {
namespace {

// Intensity centroid and total of (image - background) over the image.
Eigen::Vector3d Moments0And1(const cv::Mat& img, double background) {
  double s = 0, sx = 0, sy = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double w = std::abs(img.at<uchar>(y, x) - background);
      s += w;
      sx += w * x;
      sy += w * y;
    }
  return {sx / s, sy / s, s};
}

TEST(Splat, UniformEllipseCentroidIsSubPixelAccurate) {
  Rng rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat img(64, 64, CV_8U, cv::Scalar(200));
    Splat s;
    s.centre = Eigen::Vector2d(32 + rng.Uniform(-1, 1), 31 + rng.Uniform(-1, 1));
    const double a = rng.Uniform(1.0, 6.0), b = rng.Uniform(1.0, 6.0), th = rng.Uniform(0, M_PI);
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(th).toRotationMatrix();
    s.cov = r * Eigen::Vector2d(a * a, b * b).asDiagonal() * r.transpose();
    s.colour[0] = 30;
    DrawSplat(s, &img);
    const Eigen::Vector3d m = Moments0And1(img, 200);
    EXPECT_LT((m.head<2>() - s.centre).norm(), 0.05) << a << " " << b;
    // The drawn area matches the ellipse's (4 pi sqrt(det)) to a few percent.
    const double area = m.z() / 170.0;
    EXPECT_NEAR(area, 4 * M_PI * a * b, 0.06 * 4 * M_PI * a * b + 2) << a << " " << b;
  }
}

TEST(Splat, SmallFootprintsKeepTheirEnergyAndCentre) {
  Rng rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat img(32, 32, CV_8U, cv::Scalar(200));
    Splat s;
    s.centre = Eigen::Vector2d(16 + rng.Uniform(-1, 1), 16 + rng.Uniform(-1, 1));
    const double sigma = rng.Uniform(0.2, 0.9);  // a 1-3 px drone
    s.cov = sigma * sigma * Eigen::Matrix2d::Identity();
    s.colour[0] = 0;
    s.alpha = 0.5;
    const Splat r = ResolveSmallSplat(s, 0.6);
    EXPECT_EQ(r.profile, SplatProfile::kGaussian);
    DrawSplat(r, &img);
    const Eigen::Vector3d m = Moments0And1(img, 200);
    const double energy = 0.5 * 200 * 4 * M_PI * sigma * sigma;
    EXPECT_NEAR(m.z(), energy, 0.12 * energy + 8) << sigma;
    EXPECT_LT((m.head<2>() - s.centre).norm(), 0.15);
  }
}

TEST(Splat, ConeProfilePeaksAtTheCentreAndFallsLinearly) {
  cv::Mat img(64, 64, CV_8U, cv::Scalar(0));
  Splat s;
  s.centre = Eigen::Vector2d(30, 30);
  s.cov = 16 * Eigen::Matrix2d::Identity();  // rim at 8 px
  s.profile = SplatProfile::kCone;
  s.blend = SplatBlend::kAdd;
  s.colour[0] = 200;
  DrawSplat(s, &img);
  EXPECT_EQ(img.at<uchar>(30, 30), 200);
  EXPECT_NEAR(img.at<uchar>(30, 34), 100, 1);  // half way to the rim
  EXPECT_EQ(img.at<uchar>(30, 39), 0);
}

}  // namespace
}  // namespace skywatch::sim
