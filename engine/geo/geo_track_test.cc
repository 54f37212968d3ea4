#include "engine/geo/geo_track.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace skywatch::geo {
namespace {

TEST(GeoTrack, CourseAndSpeed) {
  EXPECT_NEAR(CourseDeg({0, 5, 0}), 0.0, 1e-12);
  EXPECT_NEAR(CourseDeg({5, 0, 1}), 90.0, 1e-12);
  EXPECT_NEAR(CourseDeg({0, -5, 0}), 180.0, 1e-12);
  EXPECT_NEAR(CourseDeg({-5, 0, 0}), 270.0, 1e-12);
  EXPECT_NEAR(CourseDeg({1, 1, 0}), 45.0, 1e-12);
  EXPECT_EQ(CourseDeg({0, 0, 3}), 0.0);
  EXPECT_NEAR(GroundSpeed({3, 4, 12}), 5.0, 1e-12);
}

TEST(GeoTrack, ErrorsFromTheCovariance) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c(0, 0) = 4;  // 2 m east
  c(1, 1) = 1;  // 1 m north
  c(2, 2) = 9;  // 3 m up
  EXPECT_NEAR(CircularErrorM(c), 2.0, 1e-12);
  EXPECT_NEAR(VerticalErrorM(c), 3.0, 1e-12);
  c(0, 1) = c(1, 0) = 1.5;  // eigenvalues of [[4,1.5],[1.5,1]]: 2.5 +- sqrt(2.25+2.25)
  EXPECT_NEAR(CircularErrorM(c), std::sqrt(2.5 + std::sqrt(4.5)), 1e-12);
}

TEST(GeoTrack, VelocityAndCovarianceAreRotatedToTheTarget) {
  const SiteFrame site({51.1789, -1.8262, 100.0});
  // At the origin the site frame is ENU: nothing changes.
  Eigen::Matrix3d c;
  c << 4, 0.5, 0.1, 0.5, 1, 0.2, 0.1, 0.2, 9;
  const GeoTrackState at0 = ToGeoTrackState(site, {0, 0, 0}, {1, 2, 3}, c);
  EXPECT_NEAR((at0.velocity_enu - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((*at0.covariance_enu - c).norm(), 0, 1e-12);
  // 20 km east, a velocity along the site's y axis has an east component at
  // the target (meridians converge: local north turns by about
  // dlon * sin(lat) = 0.0039 rad, towards the origin's meridian) and keeps its
  // length; the covariance keeps its trace and determinant.
  const Eigen::Vector3d p(20000, 0, 500);
  const GeoTrackState s = ToGeoTrackState(site, p, {0, 10, 0}, c);
  EXPECT_NEAR(s.velocity_enu.norm(), 10.0, 1e-9);
  const double convergence =
      20000.0 / (6378137.0 * std::cos(51.1789 * M_PI / 180)) * std::sin(51.1789 * M_PI / 180);
  EXPECT_NEAR(s.velocity_enu.x(), 10 * convergence, 1e-4);
  EXPECT_NEAR(s.covariance_enu->trace(), c.trace(), 1e-9);
  EXPECT_NEAR(s.covariance_enu->determinant(), c.determinant(), 1e-9);
  const Eigen::Matrix3d r = site.SiteFromEnuAt(p);
  EXPECT_NEAR((r * s.velocity_enu - Eigen::Vector3d(0, 10, 0)).norm(), 0, 1e-9);
  EXPECT_FALSE(ToGeoTrackState(site, p, {0, 0, 0}, std::nullopt).covariance_enu.has_value());
}

}  // namespace
}  // namespace skywatch::geo
