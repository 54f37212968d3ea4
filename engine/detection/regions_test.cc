#include "engine/detection/regions.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace skywatch {
namespace {

TEST(Regions, PropellerFragmentsMergeIntoOneRegion) {
  // A drone seen as a body and four rotor blobs with gaps of 2-3 px.
  cv::Mat fg(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(fg, cv::Rect(46, 46, 6, 6), cv::Scalar(255), cv::FILLED);  // body
  for (const auto& p :
       {cv::Point(40, 40), cv::Point(55, 40), cv::Point(40, 55), cv::Point(55, 55)}) {
    cv::rectangle(fg, cv::Rect(p, cv::Size(3, 3)), cv::Scalar(255), cv::FILLED);
  }
  const Regions r = ExtractRegions(fg, RegionOptions{});
  EXPECT_EQ(r.num_components, 5);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].x0, 40);
  EXPECT_EQ(r.regions[0].x1, 57);
  EXPECT_EQ(r.regions[0].area, 36 + 4 * 9);
  EXPECT_EQ(r.regions[0].labels.size(), 5u);
}

TEST(Regions, DistantObjectsStaySeparate) {
  cv::Mat fg(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(fg, cv::Rect(10, 10, 5, 5), cv::Scalar(255), cv::FILLED);
  cv::rectangle(fg, cv::Rect(30, 10, 5, 5), cv::Scalar(255), cv::FILLED);  // gap 15 px
  const Regions r = ExtractRegions(fg, RegionOptions{});
  EXPECT_EQ(r.regions.size(), 2u);
}

TEST(Regions, SizeAndShapeLimits) {
  cv::Mat fg(200, 200, CV_8UC1, cv::Scalar(0));
  fg.at<std::uint8_t>(5, 5) = 255;                                             // 1 px: too small
  cv::rectangle(fg, cv::Rect(20, 100, 60, 2), cv::Scalar(255), cv::FILLED);    // a line
  cv::rectangle(fg, cv::Rect(100, 100, 80, 80), cv::Scalar(255), cv::FILLED);  // too big (> 40)
  cv::rectangle(fg, cv::Rect(20, 20, 6, 5), cv::Scalar(255), cv::FILLED);      // kept
  const Regions r = ExtractRegions(fg, RegionOptions{});
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].x0, 20);
  EXPECT_EQ(r.regions[0].area, 30);
  // Every pixel of the kept region maps to it through its label.
  const int label = r.labels.at<int>(22, 22);
  EXPECT_EQ(r.region_of_label[label], 0);
  EXPECT_EQ(r.region_of_label[r.labels.at<int>(5, 5)], -1);
}

TEST(Regions, TooManyComponentsMarksTheMaskUnusable) {
  cv::Mat fg(100, 100, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < 100; y += 2) {
    for (int x = 0; x < 100; x += 2) fg.at<std::uint8_t>(y, x) = 255;
  }
  RegionOptions o;
  o.max_components = 100;
  EXPECT_FALSE(ExtractRegions(fg, o).usable);
}

TEST(RegionOptions, CheckNamesTheField) {
  RegionOptions o;
  o.max_elongation = 0.5;
  try {
    o.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_elongation"), std::string::npos);
  }
}

}  // namespace
}  // namespace skywatch
