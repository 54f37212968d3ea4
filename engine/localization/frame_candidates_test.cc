#include "engine/localization/frame_candidates.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skywatch {
namespace {

Rig TwoCameraRig() {
  Rig rig;
  rig.cameras.resize(2);
  rig.cameras[0].id = "a";
  rig.cameras[1].id = "b";
  return rig;
}

Observation2d Row(FrameIndex frame, double t, const CameraId& camera, double x, double y) {
  Observation2d row;
  row.frame = frame;
  row.t = t;
  row.camera = camera;
  row.x = x;
  row.y = y;
  return row;
}

TEST(FrameCandidates, OneSetInRigOrderKeepingRowOrder) {
  const auto set = MakeFrameCandidates(
      7, 123, TwoCameraRig(), {Row(0, 0, "b", 1, 2), Row(0, 0, "a", 3, 4), Row(0, 0, "b", 5, 6)});
  EXPECT_EQ(set.frame, 7);
  EXPECT_EQ(set.time, 123);
  ASSERT_EQ(set.pixels.size(), 2u);
  ASSERT_EQ(set.pixels[0].size(), 1u);
  EXPECT_EQ(set.pixels[0][0], Eigen::Vector2d(3, 4));
  ASSERT_EQ(set.pixels[1].size(), 2u);
  EXPECT_EQ(set.pixels[1][0], Eigen::Vector2d(1, 2));
  EXPECT_EQ(set.pixels[1][1], Eigen::Vector2d(5, 6));
}

TEST(FrameCandidates, GroupsByFrameInFrameOrder) {
  const auto sets =
      GroupByFrame({Row(3, 0.3, "a", 1, 1), Row(1, 0.1, "b", 2, 2), Row(3, 0.3, "b", 3, 3)},
                   TwoCameraRig(), "obs.csv");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].frame, 1);
  EXPECT_EQ(sets[0].time, SecondsToNs(0.1));
  EXPECT_TRUE(sets[0].pixels[0].empty());
  EXPECT_EQ(sets[0].pixels[1].size(), 1u);
  EXPECT_EQ(sets[1].frame, 3);
  EXPECT_EQ(sets[1].pixels[0].size(), 1u);
  EXPECT_EQ(sets[1].pixels[1].size(), 1u);
}

TEST(FrameCandidates, BadRowsNameTheSource) {
  try {
    GroupByFrame({Row(0, 0, "zz", 1, 1)}, TwoCameraRig(), "obs.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "obs.csv: unknown camera 'zz'");
  }
  try {
    GroupByFrame({Row(2, 0.0, "a", 1, 1), Row(2, 0.5, "b", 1, 1)}, TwoCameraRig(), "obs.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("obs.csv: frame 2 has rows with different t"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace skywatch
