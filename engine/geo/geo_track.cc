#include "engine/geo/geo_track.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace skywatch::geo {

GeoTrackState ToGeoTrackState(const SiteFrame& site, const Eigen::Vector3d& position_in_site,
                              const Eigen::Vector3d& velocity_in_site,
                              const std::optional<Eigen::Matrix3d>& covariance_in_site) {
  GeoTrackState s;
  Eigen::Matrix3d site_from_enu;
  s.position = site.ToGeodetic(position_in_site, &site_from_enu);
  s.velocity_enu = site_from_enu.transpose() * velocity_in_site;
  if (covariance_in_site) {
    const Eigen::Matrix3d c = site_from_enu.transpose() * *covariance_in_site * site_from_enu;
    s.covariance_enu = 0.5 * (c + c.transpose());
  }
  return s;
}

double CourseDeg(const Eigen::Vector3d& v) {
  if (v.x() == 0 && v.y() == 0) return 0;
  double deg = std::atan2(v.x(), v.y()) * 180.0 / M_PI;  // from north towards east
  if (deg < 0) deg += 360.0;
  return deg >= 360.0 ? 0.0 : deg;
}

double GroundSpeed(const Eigen::Vector3d& v) { return std::hypot(v.x(), v.y()); }

double CircularErrorM(const Eigen::Matrix3d& c) {
  const Eigen::Matrix2d h = c.topLeftCorner<2, 2>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(h, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

double VerticalErrorM(const Eigen::Matrix3d& c) { return std::sqrt(std::max(0.0, c(2, 2))); }

}  // namespace skywatch::geo
