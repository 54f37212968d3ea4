#include "engine/calibration/spot_coverage.h"

#include <gtest/gtest.h>

#include "engine/calibration/synthetic_flight.h"

namespace skywatch {
namespace {

Rig TwoCameras() {
  Rig rig;
  for (const char* id : {"cam1", "cam2"}) {
    RigCamera rc;
    rc.id = id;
    rc.camera = MakeTestFisheye(160.0);
    rig.cameras.push_back(rc);
  }
  return rig;
}

Observation2d Spot(FrameIndex frame, const char* camera, double x, double y) {
  Observation2d o;
  o.frame = frame;
  o.camera = camera;
  o.x = x;
  o.y = y;
  return o;
}

TEST(SpotCoverage, CountsCellsAndNamesEmptyRegions) {
  const Rig rig = TwoCameras();
  std::vector<Observation2d> spots;
  // cam1: spots on the upper half only (rows 0..511) at every in-view cell
  // centre; cam2: none in frame 0..9, one spot in the centre of frames 5..9.
  FrameIndex f = 0;
  for (int gy = 0; gy < 4; ++gy)
    for (int gx = 0; gx < 8; ++gx) spots.push_back(Spot(f++, "cam1", gx * 128 + 64, gy * 128 + 64));
  for (FrameIndex k = 5; k < 10; ++k) spots.push_back(Spot(k, "cam2", 512, 512));
  spots.push_back(Spot(3, "cam9", 1, 1));  // unknown camera: ignored
  SpotCoverageOptions opt;
  opt.target_correspondences = 5;
  const SpotCoverage c = AssessSpotCoverage(rig, spots, opt);
  ASSERT_EQ(c.cameras.size(), 2u);
  const CameraCoverage& a = c.cameras[0];
  EXPECT_EQ(a.spots, 32);
  EXPECT_EQ(a.grid, 8);
  EXPECT_EQ(a.cells[0 * 8 + 3], 1);
  EXPECT_EQ(a.cells[5 * 8 + 3], 0);
  // The 160 degree fisheye's image circle leaves the far corners out of view.
  EXPECT_FALSE(a.in_view[0]);
  EXPECT_TRUE(a.in_view[3 * 8 + 3]);
  int in_view = 0, in_view_top = 0;
  for (int i = 0; i < 64; ++i) {
    in_view += a.in_view[i];
    in_view_top += i < 32 && a.in_view[i];
  }
  EXPECT_NEAR(a.fraction, static_cast<double>(in_view_top) / in_view, 1e-12);
  // Rows 0..3 of 8: the top third and half the middle third are covered.
  EXPECT_EQ(a.empty_regions, (std::vector<std::string>{"lower left", "bottom", "lower right"}));
  EXPECT_EQ(c.cameras[1].spots, 5);
  EXPECT_EQ(c.cameras[1].empty_regions.size(), 8u);
  // Frames 5..9 have two cameras.
  EXPECT_EQ(c.correspondences, 5);
  EXPECT_TRUE(c.enough);
  ASSERT_EQ(c.guidance.size(), 3u);
  EXPECT_EQ(c.guidance[0], "cam1 has no spots in its lower left, bottom and lower right");
  EXPECT_EQ(c.guidance[2], "enough spots: 5 / 5");
}

TEST(SpotCoverage, CameraWithoutSpotsAndTooFewCorrespondences) {
  const Rig rig = TwoCameras();
  const std::vector<Observation2d> spots = {Spot(0, "cam1", 500, 500)};
  const SpotCoverage c = AssessSpotCoverage(rig, spots);
  EXPECT_EQ(c.correspondences, 0);
  EXPECT_FALSE(c.enough);
  EXPECT_EQ(c.cameras[1].fraction, 0.0);
  ASSERT_EQ(c.guidance.size(), 3u);
  EXPECT_EQ(c.guidance[1], "cam2 has no spots: fly the lamp where it can see it");
  EXPECT_EQ(c.guidance[2], "more spots needed: 0 / 400");
  SpotCoverageOptions bad;
  bad.grid = 2;
  EXPECT_THROW(AssessSpotCoverage(rig, spots, bad), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
