// GET /api/v1/tracks/geojson (docs/c2.md "GeoJSON"): the live tracks in
// WGS84, checked against the ellipsoid's radii of curvature, not against the
// converter the server uses.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/geo/site_frame.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A small offset (east, north, up metres) from `origin` in degrees and
// metres, to first order: the meridional radius M and the prime-vertical
// radius N of the WGS84 ellipsoid at the origin's latitude.
GeodeticPoint FirstOrderOffset(const GeodeticPoint& origin, double e, double n, double u) {
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = origin.lat_deg * kPi / 180;
  const double w = 1 - e2 * std::sin(phi) * std::sin(phi);
  const double m = a * (1 - e2) / std::pow(w, 1.5) + origin.alt_m;
  const double nn = a / std::sqrt(w) + origin.alt_m;
  return {origin.lat_deg + n / m * 180 / kPi, origin.lon_deg + e / (nn * std::cos(phi)) * 180 / kPi,
          origin.alt_m + u};
}

TEST(GeoJson, LiveTracksAreWgs84PointsWithTheTrackFields) {
  const GeodeticPoint origin{51.1789, -1.8262, 100.0};
  ServerOptions options;
  options.api.site_origin = origin;
  TestServer s(options);
  HttpClient client(s.port());
  const events::TrackUpdate update = MakeTracks(3, 3);
  s.bus.Publish(update);
  ASSERT_TRUE(WaitFor([&] { return client.Get("/api/v1/tracks", s.viewer).Json().size() == 3; }));

  EXPECT_EQ(client.Get("/api/v1/tracks/geojson").status, 401);
  const auto r = client.Get("/api/v1/tracks/geojson", s.viewer);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "application/geo+json");
  const auto j = r.Json();
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_EQ(j["frame"], 3);
  EXPECT_DOUBLE_EQ(j["site"]["lat_deg"].get<double>(), origin.lat_deg);
  ASSERT_EQ(j["features"].size(), 3u);
  const geo::SiteFrame site(origin);
  for (std::size_t i = 0; i < 3; ++i) {
    const events::TrackState& track = update.tracks[i];
    const auto& f = j["features"][i];
    EXPECT_EQ(f["type"], "Feature");
    EXPECT_EQ(f["id"], track.id);
    ASSERT_EQ(f["geometry"]["type"], "Point");
    const auto& c = f["geometry"]["coordinates"];
    ASSERT_EQ(c.size(), 3u);  // [lon, lat, height above the ellipsoid]
    const GeodeticPoint p{c[1].get<double>(), c[0].get<double>(), c[2].get<double>()};
    // Within 22 m of the origin the first-order offset is good to ~0.1 mm
    // horizontally (x^2 / 2R) and the height gains (x^2 + y^2) / 2R < 0.1 mm.
    const GeodeticPoint expected =
        FirstOrderOffset(origin, track.position[0], track.position[1], track.position[2]);
    const double m_per_deg = 111e3;
    EXPECT_NEAR(p.lat_deg, expected.lat_deg, 1e-3 / m_per_deg) << i;
    EXPECT_NEAR(p.lon_deg, expected.lon_deg, 1e-3 / (m_per_deg * 0.62)) << i;
    EXPECT_NEAR(p.alt_m, expected.alt_m, 1e-3) << i;
    // And back into the site frame within 0.01 m (issue 19's bound).
    const Eigen::Vector3d back = site.ToSite(p);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], track.position[k], 0.01) << i;

    const auto& q = f["properties"];
    EXPECT_EQ(q["id"], track.id);
    EXPECT_EQ(q["state"], "confirmed");
    EXPECT_EQ(q["class"], TargetClassName(track.target_class));
    EXPECT_DOUBLE_EQ(q["class_score"].get<double>(), track.class_score);
    // Velocity (1, 0, -0.5) m/s: east at 1 m/s, sinking; course 90 deg.
    EXPECT_NEAR(q["velocity_enu"][0].get<double>(), 1.0, 1e-5);
    EXPECT_NEAR(q["velocity_enu"][2].get<double>(), -0.5, 1e-5);
    EXPECT_NEAR(q["course_deg"].get<double>(), 90.0, 1e-3);
    EXPECT_NEAR(q["speed_mps"].get<double>(), 1.0, 1e-5);
    // Covariance 0.5 m^2 on each axis: 1-sigma errors sqrt(0.5).
    EXPECT_NEAR(q["horizontal_error_m"].get<double>(), std::sqrt(0.5), 1e-6);
    EXPECT_NEAR(q["vertical_error_m"].get<double>(), std::sqrt(0.5), 1e-6);
  }
}

TEST(GeoJson, WithoutASiteOriginIsNotFoundSayingWhy) {
  TestServer s;
  HttpClient client(s.port());
  const auto r = client.Get("/api/v1/tracks/geojson", s.viewer);
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(r.Json()["error"].get<std::string>().find("WGS84 origin"), std::string::npos);
}

// GET /site: the origin the server computes WGS84 from (the console's
// lat/lon when the rig document has no `site`, e.g. the demo's c2.site).
TEST(GeoJson, SiteNamesTheOriginOrNull) {
  ServerOptions options;
  options.api.site_origin = GeodeticPoint{51.1789, -1.8262, 100.0};
  TestServer s(options);
  HttpClient client(s.port());
  EXPECT_EQ(client.Get("/api/v1/site").status, 401);
  auto r = client.Get("/api/v1/site", s.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_DOUBLE_EQ(r.Json()["origin"]["lat_deg"].get<double>(), 51.1789);
  EXPECT_DOUBLE_EQ(r.Json()["origin"]["lon_deg"].get<double>(), -1.8262);
  EXPECT_DOUBLE_EQ(r.Json()["origin"]["alt_m"].get<double>(), 100.0);

  TestServer none;
  HttpClient other(none.port());
  r = other.Get("/api/v1/site", none.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_TRUE(r.Json()["origin"].is_null());
}

}  // namespace
}  // namespace skywatch::server::testing
