// Round trips, agreement with OpenCV and Jacobians for every camera model.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "engine/camera/camera.h"

namespace skywatch {
namespace {

Camera Fisheye(double k2nd = 0.0, std::optional<double> fov = std::nullopt) {
  // A 1024x1024, ~170 degree lens similar to the seed's Kowa LM4NCL.
  return Camera(CameraModelId::kKannalaBrandt, 1024, 1024,
                {330.0, 331.5, 511.6, 512.4, 0.012, -0.004, 0.0011, -0.0002, k2nd}, fov);
}
Camera RadTan() {
  return Camera(CameraModelId::kPinholeRadTan, 1920, 1080,
                {1400.0, 1395.0, 962.0, 541.0, -0.12, 0.05, 0.0007, -0.0005, -0.01});
}
Camera Pinhole() {
  return Camera(CameraModelId::kPinhole, 1280, 720, {900.0, 905.0, 640.5, 359.5});
}

// Every pixel on a grid that unprojects must reproject to itself.
void ExpectRoundTrip(const Camera& cam, int step, double tol_px) {
  int tested = 0;
  for (int v = 0; v < cam.height(); v += step) {
    for (int u = 0; u < cam.width(); u += step) {
      const Eigen::Vector2d px(u + 0.25, v + 0.75);
      const auto b = cam.CamFromImg(px);
      if (!b) continue;
      ASSERT_NEAR(b->norm(), 1.0, 1e-12);
      const auto back = cam.ImgFromCam(*b);
      ASSERT_TRUE(back.has_value()) << u << "," << v;
      ASSERT_LT((*back - px).norm(), tol_px) << "pixel " << u << "," << v;
      ++tested;
    }
  }
  EXPECT_GT(tested, 100);
}

TEST(CameraModels, PinholeRoundTripWholeImage) { ExpectRoundTrip(Pinhole(), 7, 1e-6); }
TEST(CameraModels, RadTanRoundTripWholeImage) { ExpectRoundTrip(RadTan(), 9, 1e-6); }
TEST(CameraModels, KannalaBrandtRoundTripWholeImage) { ExpectRoundTrip(Fisheye(), 5, 1e-6); }
TEST(CameraModels, KannalaBrandtWithSecondStageRoundTrip) {
  ExpectRoundTrip(Fisheye(-0.003), 5, 1e-6);
}

TEST(CameraModels, KannalaBrandtRoundTripUpToModelLimit) {
  for (double k2nd : {0.0, 0.002, -0.003}) {
    const Camera cam = Fisheye(k2nd);
    const double limit = cam.MaxFieldAngle();
    EXPECT_GT(limit, M_PI / 2) << "a fisheye model must hold past 90 degrees";
    for (double theta = 0.0; theta < limit; theta += limit / 500) {
      for (double phi = -M_PI; phi < M_PI; phi += 0.37) {
        const Eigen::Vector3d ray(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                  std::cos(theta));
        const auto px = cam.ImgFromCam(ray);
        ASSERT_TRUE(px) << theta;
        const auto b = cam.CamFromImg(*px);
        ASSERT_TRUE(b) << theta;
        ASSERT_LT((*b - ray).norm(), 1e-9) << "theta " << theta;
        ASSERT_LT((*cam.ImgFromCam(*b) - *px).norm(), 1e-6);
      }
    }
  }
}

TEST(CameraModels, KannalaBrandtAgreesWithOpenCvFisheye) {
  const Camera cam = Fisheye();
  const auto& p = cam.params();
  const cv::Matx33d K(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
  const cv::Vec4d D(p[4], p[5], p[6], p[7]);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> xy(-2.0, 2.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(xy(rng), xy(rng), 1.0);  // OpenCV needs z > 0
  std::vector<cv::Point2d> ocv;
  cv::fisheye::projectPoints(pts, ocv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto px = cam.ImgFromCam(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
    ASSERT_TRUE(px);
    EXPECT_NEAR(px->x(), ocv[i].x, 1e-6);
    EXPECT_NEAR(px->y(), ocv[i].y, 1e-6);
  }
}

TEST(CameraModels, RadTanAndPinholeAgreeWithOpenCv) {
  for (const Camera& cam : {RadTan(), Pinhole()}) {
    const auto& p = cam.params();
    const cv::Matx33d K(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
    std::vector<double> dist(5, 0.0);
    if (cam.model() == CameraModelId::kPinholeRadTan) dist = {p[4], p[5], p[6], p[7], p[8]};
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> xy(-0.6, 0.6);
    std::vector<cv::Point3d> pts;
    for (int i = 0; i < 2000; ++i) pts.emplace_back(xy(rng), xy(rng) * 0.6, 1.0);
    std::vector<cv::Point2d> ocv;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, ocv);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto px = cam.ImgFromCam(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z) * 3.0);
      ASSERT_TRUE(px);
      EXPECT_NEAR(px->x(), ocv[i].x, 1e-6);
      EXPECT_NEAR(px->y(), ocv[i].y, 1e-6);
    }
  }
}

TEST(CameraModels, JacobiansAgreeWithFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (const Camera& cam : {Fisheye(), Fisheye(0.002), RadTan(), Pinhole()}) {
    int checked = 0;
    for (int i = 0; i < 500; ++i) {
      Eigen::Vector3d ray(d(rng), d(rng), d(rng) * 0.5 + 0.8);
      if (cam.model() != CameraModelId::kKannalaBrandt) ray.head<2>() *= 0.4;
      Eigen::Matrix<double, 2, 3> J;
      const auto px = cam.ImgFromCam(ray, &J);
      if (!px) continue;
      ++checked;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6;
        Eigen::Vector3d rp = ray, rm = ray;
        rp[k] += h;
        rm[k] -= h;
        const Eigen::Vector2d num = (*cam.ImgFromCam(rp) - *cam.ImgFromCam(rm)) / (2 * h);
        EXPECT_NEAR(num.x(), J(0, k), 1e-4 * (1 + std::abs(J(0, k))));
        EXPECT_NEAR(num.y(), J(1, k), 1e-4 * (1 + std::abs(J(1, k))));
      }
    }
    EXPECT_GT(checked, 300);
  }
}

TEST(CameraModels, JacobianOnTheOpticalAxis) {
  const Camera cam = Fisheye();
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(cam.ImgFromCam(Eigen::Vector3d(0, 0, 2), &J));
  EXPECT_NEAR(J(0, 0), cam.params()[0] / 2, 1e-9);
  EXPECT_NEAR(J(1, 1), cam.params()[1] / 2, 1e-9);
}

TEST(CameraModels, VisibilityFollowsFieldOfView) {
  const Camera cam = Fisheye(0.0, 150.0);
  EXPECT_NEAR(cam.MaxFieldAngle(), 75.0 * M_PI / 180, 1e-12);
  const double in = 74.9 * M_PI / 180, out = 75.1 * M_PI / 180;
  EXPECT_TRUE(cam.InFieldOfView({std::sin(in), 0, std::cos(in)}));
  EXPECT_FALSE(cam.InFieldOfView({std::sin(out), 0, std::cos(out)}));
  EXPECT_FALSE(Pinhole().ImgFromCam(Eigen::Vector3d(0, 0, -1)).has_value());
}

TEST(CameraModels, RejectsBadParameters) {
  EXPECT_THROW(Camera(CameraModelId::kPinhole, 10, 10, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(Camera(CameraModelId::kPinhole, 10, 10, {-1, 1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(Camera(CameraModelId::kPinhole, 0, 10, {1, 1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(Camera(CameraModelId::kPinhole, 10, 10, {NAN, 1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(CameraModelFromName("fisheye"), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
