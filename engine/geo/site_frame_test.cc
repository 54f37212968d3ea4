#include "engine/geo/site_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace skywatch::geo {
namespace {

const GeodeticPoint kOrigin{51.1789, -1.8262, 100.0};

// ../shared/reference/c2/README.md: GeographicLib's CartConvert -r -l
// 51.1789 -1.8262 100 and the ECEF formulas there, to 1e-9 deg and 0.1 mm.
TEST(SiteFrame, MatchesCartConvertVectors) {
  const SiteFrame site(kOrigin);
  struct Case {
    double e, n, u, lat, lon, h;
  };
  const Case cases[] = {{0, 0, 0, 51.178900000, -1.826200000, 100.0000},
                        {100, 200, 50, 51.180697674, -1.824769923, 150.0039},
                        {-1500, 2500, 120, 51.201368779, -1.847660518, 220.6663},
                        {5000, -3000, 800, 51.151916045, -1.754749034, 902.6614}};
  for (const Case& c : cases) {
    const GeodeticPoint g = site.ToGeodetic({c.e, c.n, c.u});
    EXPECT_NEAR(g.lat_deg, c.lat, 1e-9) << c.e << " " << c.n << " " << c.u;
    EXPECT_NEAR(g.lon_deg, c.lon, 1e-9);
    EXPECT_NEAR(g.alt_m, c.h, 1e-4);
    const Eigen::Vector3d back = site.ToSite(g);
    EXPECT_NEAR((back - Eigen::Vector3d(c.e, c.n, c.u)).norm(), 0.0, 1e-6);
  }
}

TEST(SiteFrame, EnuAtTheTargetIsTheGeodeticDirections) {
  const SiteFrame site(kOrigin);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5000, -3000, 800),
                                   Eigen::Vector3d(-20000, 15000, 3000)}) {
    const Eigen::Matrix3d r = site.SiteFromEnuAt(p);
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    const GeodeticPoint g = site.ToGeodetic(p);
    const double step = 1e-6;  // deg
    const Eigen::Vector3d north =
        site.ToSite({g.lat_deg + step, g.lon_deg, g.alt_m}) - site.ToSite(g);
    const Eigen::Vector3d east =
        site.ToSite({g.lat_deg, g.lon_deg + step, g.alt_m}) - site.ToSite(g);
    const Eigen::Vector3d up = site.ToSite({g.lat_deg, g.lon_deg, g.alt_m + 1}) - site.ToSite(g);
    EXPECT_NEAR((r * Eigen::Vector3d::UnitY() - north.normalized()).norm(), 0, 1e-6);
    EXPECT_NEAR((r * Eigen::Vector3d::UnitX() - east.normalized()).norm(), 0, 1e-6);
    EXPECT_NEAR((r * Eigen::Vector3d::UnitZ() - up.normalized()).norm(), 0, 1e-6);
    // Metres per degree agree with the same finite differences.
    const MetresPerDegree mpd = MetresPerDegreeAt(g);
    EXPECT_NEAR(north.norm() / step, mpd.lat, 1e-3 * mpd.lat * 1e-3);
    EXPECT_NEAR(east.norm() / step, mpd.lon, 1e-3 * mpd.lon * 1e-3);
  }
  // Far from the origin, north at the target is not the site's y axis.
  const Eigen::Matrix3d far = site.SiteFromEnuAt({5000, 0, 0});
  EXPECT_GT(std::acos(far(1, 1)) * 180 / M_PI, 0.03);
}

TEST(SiteFrame, RefusesAnOriginOutOfRange) {
  EXPECT_THROW(SiteFrame({91, 0, 0}), std::invalid_argument);
  EXPECT_THROW(SiteFrame({0, 181, 0}), std::invalid_argument);
  EXPECT_THROW(SiteFrame({0, 0, NAN}), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch::geo
