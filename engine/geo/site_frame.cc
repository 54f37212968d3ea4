#include "engine/geo/site_frame.h"

#include <GeographicLib/Constants.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace skywatch::geo {
namespace {

const GeodeticPoint& Checked(const GeodeticPoint& p) {
  if (!(std::abs(p.lat_deg) <= 90) || !(std::abs(p.lon_deg) <= 180) || !std::isfinite(p.alt_m))
    throw std::invalid_argument("site origin out of range (lat [-90, 90], lon [-180, 180])");
  return p;
}

}  // namespace

SiteFrame::SiteFrame(const GeodeticPoint& origin)
    : origin_(Checked(origin)), local_(origin.lat_deg, origin.lon_deg, origin.alt_m) {}

GeodeticPoint SiteFrame::ToGeodetic(const Eigen::Vector3d& p) const {
  GeodeticPoint g;
  local_.Reverse(p.x(), p.y(), p.z(), g.lat_deg, g.lon_deg, g.alt_m);
  return g;
}

Eigen::Vector3d SiteFrame::ToSite(const GeodeticPoint& g) const {
  Eigen::Vector3d p;
  local_.Forward(g.lat_deg, g.lon_deg, g.alt_m, p.x(), p.y(), p.z());
  return p;
}

GeodeticPoint SiteFrame::ToGeodetic(const Eigen::Vector3d& p,
                                    Eigen::Matrix3d* site_from_enu) const {
  std::vector<double> m(9);
  GeodeticPoint g;
  local_.Reverse(p.x(), p.y(), p.z(), g.lat_deg, g.lon_deg, g.alt_m, m);  // v_site = M v_enu
  for (int i = 0; i < 9; ++i) (*site_from_enu)(i / 3, i % 3) = m[i];      // (row-major)
  return g;
}

Eigen::Matrix3d SiteFrame::SiteFromEnuAt(const Eigen::Vector3d& p) const {
  Eigen::Matrix3d r;
  ToGeodetic(p, &r);
  return r;
}

MetresPerDegree MetresPerDegreeAt(const GeodeticPoint& g) {
  const double a = GeographicLib::Constants::WGS84_a();
  const double f = GeographicLib::Constants::WGS84_f();
  const double e2 = f * (2 - f);
  const double s = std::sin(g.lat_deg * M_PI / 180.0);
  const double w = 1 - e2 * s * s;
  const double prime_vertical = a / std::sqrt(w);
  const double meridional = a * (1 - e2) / (w * std::sqrt(w));
  const double rad = M_PI / 180.0;
  return {(meridional + g.alt_m) * rad,
          (prime_vertical + g.alt_m) * std::cos(g.lat_deg * rad) * rad};
}

}  // namespace skywatch::geo
