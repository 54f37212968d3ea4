#pragma once
// A track's state in what the C2 formats speak: WGS84 position, velocity and
// position covariance in the East-North-Up frame at the target, and the
// numbers derived from them (course, ground speed, 1-sigma errors).
#include <Eigen/Core>
#include <optional>

#include "engine/core/geodetic.h"
#include "engine/geo/site_frame.h"

namespace skywatch::geo {

struct GeoTrackState {
  GeodeticPoint position;
  Eigen::Vector3d velocity_enu = Eigen::Vector3d::Zero();  // east, north, up at the target, m/s
  std::optional<Eigen::Matrix3d> covariance_enu;           // at the target, m^2
};

// `covariance_in_site`: the position covariance in the site frame (m^2), or
// none. Rotated, not approximated: C_enu = R^T C_site R with R =
// SiteFromEnuAt(position).
GeoTrackState ToGeoTrackState(const SiteFrame& site, const Eigen::Vector3d& position_in_site,
                              const Eigen::Vector3d& velocity_in_site,
                              const std::optional<Eigen::Matrix3d>& covariance_in_site);

// Degrees clockwise from true north, [0, 360); 0 for a hovering target.
double CourseDeg(const Eigen::Vector3d& velocity_enu);
double GroundSpeed(const Eigen::Vector3d& velocity_enu);
// Horizontal 1-sigma error as one radius: the square root of the larger
// eigenvalue of the east-north covariance (the worst horizontal direction).
double CircularErrorM(const Eigen::Matrix3d& covariance_enu);
// Vertical 1-sigma error: sqrt of the up variance.
double VerticalErrorM(const Eigen::Matrix3d& covariance_enu);

}  // namespace skywatch::geo
