#include "engine/alerts/zone.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace skywatch::alerts {
namespace {

Zone Cylinder(double cx, double cy, double r, double z0, double z1) {
  return Zone{"c", CylinderShape{{cx, cy}, r}, z0, z1};
}

// An L shape: the square [0,20]^2 without its corner [10,20]x[10,20].
Zone LShape() {
  return Zone{"l", PrismShape{{{0, 0}, {20, 0}, {20, 10}, {10, 10}, {10, 20}, {0, 20}}}, 0, 50};
}

TEST(Zone, CylinderContainment) {
  const Zone z = Cylinder(0, 0, 10, 20, 60);
  EXPECT_TRUE(Contains(z, {5, 5, 30}));
  EXPECT_FALSE(Contains(z, {8, 8, 30}));  // 11.3 m from the axis
  EXPECT_TRUE(Contains(z, {0, 0, 60}));   // the band is inclusive
  EXPECT_FALSE(Contains(z, {0, 0, 60.01}));
  EXPECT_FALSE(Contains(z, {0, 0, 19.99}));
}

TEST(Zone, NonConvexPrismContainment) {
  const Zone z = LShape();
  EXPECT_TRUE(Contains(z, {5, 15, 10}));
  EXPECT_TRUE(Contains(z, {15, 5, 10}));
  EXPECT_FALSE(Contains(z, {15, 15, 10}));  // the notch
  EXPECT_FALSE(Contains(z, {5, 5, 51}));
  EXPECT_FALSE(Contains(z, {-1, 5, 10}));
}

TEST(Zone, CylinderEntryTimeAlongTheAxisOfMotion) {
  const Zone z = Cylinder(0, 0, 10, 20, 60);
  // 30 m west at 5 m/s east: the wall (x = -10) is 20 m away, 4 s.
  EXPECT_NEAR(*EntryTime(z, {-30, 0, 40}, {5, 0, 0}, 10), 4.0, 1e-12);
  EXPECT_FALSE(EntryTime(z, {-30, 0, 40}, {5, 0, 0}, 3.9));
  EXPECT_FALSE(EntryTime(z, {-30, 0, 40}, {-5, 0, 0}, 100));  // moving away
  EXPECT_FALSE(EntryTime(z, {-30, 15, 40}, {5, 0, 0}, 100));  // passes 15 m north
  EXPECT_EQ(*EntryTime(z, {1, 1, 30}, {5, 0, 0}, 10), 0.0);   // already inside
  // Chord off the axis: y = 6 meets the circle at x = -8.
  EXPECT_NEAR(*EntryTime(z, {-30, 6, 40}, {2, 0, 0}, 20), 11.0, 1e-12);
}

TEST(Zone, EntryTimeTakesTheAltitudeBandIntoAccount) {
  const Zone z = Cylinder(0, 0, 10, 20, 60);
  EXPECT_NEAR(*EntryTime(z, {0, 0, 10}, {0, 0, 2}, 10), 5.0, 1e-12);  // climbs into the band
  // Over the disc after 4 s but at z = 18; reaches z = 20 at 5 s, still over it.
  EXPECT_NEAR(*EntryTime(z, {-30, 0, 10}, {5, 0, 2}, 10), 5.0, 1e-12);
  // Climbs through the band (20..60 m during 5..25 s) before reaching the disc
  // at 40 s: never inside.
  EXPECT_FALSE(EntryTime(z, {-210, 0, 10}, {5, 0, 2}, 100));
  EXPECT_FALSE(EntryTime(z, {0, 0, 10}, {0, 0, 0}, 100));  // hovering below
}

TEST(Zone, PrismEntryTimeThroughTheNotch) {
  const Zone z = LShape();
  // Down x = 15 from y = 25: through the notch (outside) until y = 10, 7.5 s.
  EXPECT_NEAR(*EntryTime(z, {15, 25, 10}, {0, -2, 0}, 20), 7.5, 1e-12);
  // West along y = 15 from x = 30: the notch again, then the wall x = 10 at 5 s.
  EXPECT_NEAR(*EntryTime(z, {30, 15, 10}, {-4, 0, 0}, 20), 5.0, 1e-12);
  // West along y = 5: the east wall x = 20 at 2.5 s.
  EXPECT_NEAR(*EntryTime(z, {30, 5, 10}, {-4, 0, 0}, 20), 2.5, 1e-12);
  EXPECT_FALSE(EntryTime(z, {30, 25, 10}, {-4, 0, 0}, 20));  // north of it
}

TEST(Zone, CheckRejectsBadZones) {
  EXPECT_NO_THROW(LShape().Check());
  EXPECT_NO_THROW(Cylinder(0, 0, 1, 0, 1).Check());
  EXPECT_THROW(Cylinder(0, 0, 0, 0, 1).Check(), std::invalid_argument);
  EXPECT_THROW(Cylinder(0, 0, 1, 5, 5).Check(), std::invalid_argument);
  // A bow-tie with non-zero signed area: edges 0 and 2 cross at (6.7, 6.7).
  Zone bowtie{"b", PrismShape{{{0, 0}, {10, 10}, {10, 0}, {0, 20}}}, 0, 10};
  try {
    bowtie.Check();
    ADD_FAILURE() << "a bow-tie passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("edges 0 and 2 cross"), std::string::npos) << e.what();
  }
  Zone line{"l", PrismShape{{{0, 0}, {1, 1}, {2, 2}}}, 0, 10};
  EXPECT_THROW(line.Check(), std::invalid_argument);
  Zone two{"t", PrismShape{{{0, 0}, {1, 1}}}, 0, 10};
  EXPECT_THROW(two.Check(), std::invalid_argument);
  Zone unnamed = Cylinder(0, 0, 1, 0, 1);
  unnamed.id = "";
  EXPECT_THROW(unnamed.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch::alerts
