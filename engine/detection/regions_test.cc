#include "engine/detection/regions.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace skywatch {
namespace {

// Random blobs (some touching the border) on an empty 200x150 mask.
cv::Mat RandomBlobs(std::mt19937& rng, int count) {
  cv::Mat fg(150, 200, CV_8UC1, cv::Scalar(0));
  std::uniform_int_distribution<int> x(-3, 202), y(-3, 152), r(0, 4);
  for (int i = 0; i < count; ++i) {
    cv::circle(fg, cv::Point(x(rng), y(rng)), r(rng), cv::Scalar(255), cv::FILLED);
  }
  return fg;
}

std::vector<RowSpan> TightSpans(const cv::Mat& m) {
  std::vector<RowSpan> spans(m.rows);
  for (int y = 0; y < m.rows; ++y) {
    int lo = 0, hi = m.cols;
    while (lo < hi && !m.at<std::uint8_t>(y, lo)) ++lo;
    while (hi > lo && !m.at<std::uint8_t>(y, hi - 1)) --hi;
    spans[y] = {lo, hi};
  }
  return spans;
}

TEST(BinaryMedian, SparseMedianEqualsOpenCvMedianFrameAfterFrame) {
  // The same output buffer and spans over several frames, as the detector
  // uses them: what an earlier frame left must be cleared.
  std::mt19937 rng(3);
  cv::Mat out;
  std::vector<RowSpan> out_spans;
  cv::Mat mask(150, 200, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 60, 40)).setTo(0);
  for (int frame = 0; frame < 6; ++frame) {
    const cv::Mat fg = RandomBlobs(rng, 10 + 20 * frame % 50);
    const bool masked = frame % 2 == 1;
    SparseBinaryMedian3x3(fg, masked ? mask : cv::Mat(), TightSpans(fg), &out, &out_spans);
    cv::Mat input = fg.clone(), expected;
    if (masked) cv::bitwise_and(fg, mask, input);
    cv::medianBlur(input, expected, 3);  // replicated borders, like ours
    EXPECT_EQ(cv::countNonZero(out != expected), 0) << "frame " << frame;
    EXPECT_EQ(out_spans.size(), 150u);
    const auto tight = TightSpans(expected);
    for (int y = 0; y < 150; ++y) {
      if (tight[y].empty()) {
        EXPECT_TRUE(out_spans[y].empty()) << y;
      } else {
        EXPECT_EQ(out_spans[y].begin, tight[y].begin) << y;
        EXPECT_EQ(out_spans[y].end, tight[y].end) << y;
      }
    }
  }
}

TEST(Regions, LabellingOnSpansEqualsLabellingTheWholeMask) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 5; ++trial) {
    const cv::Mat fg = RandomBlobs(rng, 40);
    const Regions whole = ExtractRegions(fg, RegionOptions{});
    const Regions sparse = ExtractRegions(fg, RegionOptions{}, cv::Mat(), TightSpans(fg));
    ASSERT_EQ(whole.num_components, sparse.num_components);
    ASSERT_EQ(whole.regions.size(), sparse.regions.size());
    for (std::size_t i = 0; i < whole.regions.size(); ++i) {
      EXPECT_EQ(whole.regions[i].x0, sparse.regions[i].x0);
      EXPECT_EQ(whole.regions[i].y0, sparse.regions[i].y0);
      EXPECT_EQ(whole.regions[i].x1, sparse.regions[i].x1);
      EXPECT_EQ(whole.regions[i].y1, sparse.regions[i].y1);
      EXPECT_EQ(whole.regions[i].area, sparse.regions[i].area);
    }
  }
}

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
