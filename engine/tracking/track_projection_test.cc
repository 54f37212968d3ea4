#include "engine/tracking/track_projection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace skywatch {
namespace {

RigCamera LookingAlongY() {
  RigCamera cam;
  cam.id = "cam1";
  cam.camera = Camera(CameraModelId::kPinhole, 1000, 800, {500.0, 500.0, 499.5, 399.5});
  // Camera z (optical axis) = world +y, camera x = world +x, camera y = -z.
  Rigid3d world_from_cam;
  world_from_cam.rotation << 1, 0, 0,  //
      0, 0, 1,                         //
      0, -1, 0;
  world_from_cam.translation = Eigen::Vector3d(0, 0, 2);
  cam.world_from_cam = world_from_cam;
  return cam;
}

TEST(TrackProjection, BearingAndAngularSigmaOfAPrediction) {
  const RigCamera cam = LookingAlongY();
  TrackPrediction p;
  p.id = 3;
  p.position = Eigen::Vector3d(0, 50, 2);  // on the optical axis, 50 m away
  p.position_covariance = Eigen::Matrix3d::Identity() * 0.25;
  TrackPrediction behind = p;
  behind.id = 4;
  behind.position = Eigen::Vector3d(0, -50, 2);
  const auto out = ProjectPredictions(cam, {p, behind});
  ASSERT_EQ(out.size(), 1u);  // the one behind the camera is dropped
  EXPECT_EQ(out[0].id, 3);
  EXPECT_TRUE(out[0].bearing_in_cam.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(out[0].range_m, 50.0, 1e-9);
  EXPECT_NEAR(out[0].angular_sigma_rad, 0.5 / 50.0, 1e-9);
  ASSERT_TRUE(out[0].pixel.has_value());
  EXPECT_NEAR(out[0].pixel->x(), 499.5, 1e-6);
  EXPECT_NEAR(out[0].pixel->y(), 399.5, 1e-6);

  // An observation 3 sigma off the predicted bearing: Mahalanobis^2 = 9.
  const double angle = 3.0 * 0.01;
  const Eigen::Vector3d observed(std::sin(angle), 0.0, std::cos(angle));
  EXPECT_NEAR(BearingMahalanobis2(out[0], observed, 0.0), 9.0, 0.01);
  EXPECT_NEAR(BearingMahalanobis2(out[0], out[0].bearing_in_cam, 0.001), 0.0, 1e-12);
  // The observation's own angular noise widens the gate.
  EXPECT_LT(BearingMahalanobis2(out[0], observed, 0.01), 5.0);
  EXPECT_TRUE(std::isinf(BearingMahalanobis2(out[0], -observed, 0.01)));
}

TEST(TrackProjection, CameraWithoutPoseProjectsNothing) {
  RigCamera cam = LookingAlongY();
  cam.world_from_cam.reset();
  TrackPrediction p;
  p.position = Eigen::Vector3d(0, 50, 2);
  EXPECT_TRUE(ProjectPredictions(cam, {p}).empty());
}

}  // namespace
}  // namespace skywatch
