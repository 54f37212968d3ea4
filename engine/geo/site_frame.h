#pragma once
// The site frame and WGS84 (spec "Geo-referencing"): the site frame is local
// East-North-Up at the rig's `site` origin (x east, y north, z up, metres);
// GeographicLib's LocalCartesian converts both ways on the WGS84 ellipsoid
// (docs/c2.md). Vectors (velocities, covariances) are turned into the local
// East-North-Up frame *at the target*, which is what every C2 format means
// by east, north and up; at 5 km from the origin the two differ by 0.045 deg.
#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>

#include "engine/core/geodetic.h"

namespace skywatch::geo {

class SiteFrame {
 public:
  // Throws std::invalid_argument for an origin out of range.
  explicit SiteFrame(const GeodeticPoint& origin);

  const GeodeticPoint& origin() const { return origin_; }

  GeodeticPoint ToGeodetic(const Eigen::Vector3d& point_in_site) const;
  // Both at once (one conversion): the position and SiteFromEnuAt of it.
  GeodeticPoint ToGeodetic(const Eigen::Vector3d& point_in_site,
                           Eigen::Matrix3d* site_from_enu) const;
  Eigen::Vector3d ToSite(const GeodeticPoint& point) const;
  // R such that v_site = R * v_enu_at_point, for a vector at `point_in_site`
  // given in the East-North-Up frame of that point; R^T the other way.
  Eigen::Matrix3d SiteFromEnuAt(const Eigen::Vector3d& point_in_site) const;

 private:
  GeodeticPoint origin_;
  GeographicLib::LocalCartesian local_;
};

// Metres per degree of latitude and of longitude at `point` (the WGS84
// meridional and prime-vertical radii of curvature plus the height), to
// turn metric errors into degrees.
struct MetresPerDegree {
  double lat = 0, lon = 0;
};
MetresPerDegree MetresPerDegreeAt(const GeodeticPoint& point);

}  // namespace skywatch::geo
