#include "engine/classification/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace skywatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> Series(int n, double fps, double hz, double amplitude, double drift_per_s) {
  std::vector<double> s(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / fps;
    s[i] = std::log(40.0) + drift_per_s * t + amplitude * std::sin(2 * kPi * hz * t + 0.3);
  }
  return s;
}

TEST(BandPower, AFlappingAreaSeriesHasPowerInTheWingBeatBand) {
  // Log area of a target growing slowly (approaching) and beating its wings
  // at 7 Hz, 30 fps, one second.
  const auto flapping = Series(30, 30.0, 7.0, 0.3, 0.2);
  EXPECT_GT(BandPowerFraction(flapping, 30.0, 2.0, 15.0), 0.8);
  EXPECT_NEAR(BandAmplitude(flapping, 30.0, 2.0, 15.0), 0.3 / std::sqrt(2.0), 0.06);
}

TEST(BandPower, ASteadyOrSlowlyChangingSeriesHasNone) {
  const auto steady = Series(30, 30.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(BandPowerFraction(steady, 30.0, 2.0, 15.0), 0.0);
  EXPECT_LT(BandAmplitude(steady, 30.0, 2.0, 15.0), 1e-9);
  // A drift and a slow (0.5 Hz) swell are outside the band.
  const auto slow = Series(30, 30.0, 0.5, 0.2, 0.5);
  EXPECT_LT(BandPowerFraction(slow, 30.0, 2.0, 15.0), 0.2);
  EXPECT_LT(BandAmplitude(slow, 30.0, 2.0, 15.0), 0.05);
}

TEST(BandPower, ShortSeriesGiveZero) {
  EXPECT_EQ(BandPowerFraction({1, 2, 3}, 30.0, 2.0, 15.0), 0.0);
}

TEST(PathCurvature, OfACircleIsOneOverItsRadius) {
  for (double r : {10.0, 40.0, 200.0}) {
    std::vector<double> xs, ys;
    for (int i = 0; i < 60; ++i) {
      const double a = i * 0.05;
      xs.push_back(100 + r * std::cos(a));
      ys.push_back(100 + r * std::sin(a));
    }
    EXPECT_NEAR(PathCurvature(xs, ys, 2.0), 1.0 / r, 0.02 / r) << r;
  }
}

TEST(PathCurvature, OfAStraightLineIsZero) {
  std::vector<double> xs, ys;
  for (int i = 0; i < 30; ++i) {
    xs.push_back(3.0 * i);
    ys.push_back(5 + 1.5 * i);
  }
  EXPECT_NEAR(PathCurvature(xs, ys, 2.0), 0.0, 1e-9);
  // Points closer than the chord are skipped: a target at rest has none.
  EXPECT_EQ(PathCurvature(std::vector<double>(10, 4.0), std::vector<double>(10, 4.0), 2.0), 0.0);
}

cv::Mat SkyWithDisc(int sky, int target, double cx, double cy, int radius) {
  cv::Mat img(120, 160, CV_8UC1, cv::Scalar(sky));
  cv::circle(img, cv::Point(static_cast<int>(cx), static_cast<int>(cy)), radius, cv::Scalar(target),
             -1);
  return img;
}

Candidate Around(double x, double y, int radius) {
  Candidate c;
  c.x = x;
  c.y = y;
  c.w = c.h = 2 * radius + 1;
  c.area = static_cast<int>(kPi * radius * radius);
  c.score = 10;
  return c;
}

TEST(MeasurePatch, PolaritySignSaysDarkerOrBrighterThanTheSky) {
  const PatchMeasure dark = MeasurePatch(SkyWithDisc(180, 60, 80, 60, 4), Around(80, 60, 4));
  EXPECT_LT(dark.polarity, -0.9);
  EXPECT_NEAR(dark.sky, 180, 1);
  EXPECT_NEAR(dark.dark, 120, 1);
  EXPECT_GT(dark.signal, 0);
  const PatchMeasure bright = MeasurePatch(SkyWithDisc(40, 200, 80, 60, 4), Around(80, 60, 4));
  EXPECT_GT(bright.polarity, 0.9);
  EXPECT_NEAR(bright.bright, 160, 1);
  // At the image corner the box and the ring are clipped, not read outside.
  const PatchMeasure corner = MeasurePatch(SkyWithDisc(40, 200, 1, 1, 3), Around(1, 1, 3));
  EXPECT_GT(corner.polarity, 0.9);
}

TEST(AtImageEdge, MarginGrowsWithTheSize) {
  FeatureOptions o;
  EXPECT_TRUE(AtImageEdge(Around(6, 60, 2), 160, 120, o));
  EXPECT_FALSE(AtImageEdge(Around(20, 60, 2), 160, 120, o));
  EXPECT_TRUE(AtImageEdge(Around(20, 60, 8), 160, 120, o));
  EXPECT_TRUE(AtImageEdge(Around(150, 60, 2), 160, 120, o));
}

// A target crossing a synthetic sky; `flap_hz` > 0 modulates its radius.
void RunTarget(double flap_hz, double start_x, FeatureVector* last, bool* has_last) {
  TrackletFeatureTracker tracker;
  std::vector<char> has;
  std::vector<FeatureVector> x;
  *has_last = false;
  for (int f = 0; f < 40; ++f) {
    const double r = flap_hz > 0 ? 4.0 + 2.0 * std::sin(2 * kPi * flap_hz * f / 30.0) : 4.0;
    const int radius = static_cast<int>(std::lround(r));
    const double cx = start_x + 2.0 * f, cy = 60;
    Candidate c = Around(cx, cy, radius);
    c.tracklet = 7;
    tracker.Process(SkyWithDisc(180, 60, cx, cy, radius), {c}, &has, &x);
    if (has[0]) {
      *last = x[0];
      *has_last = true;
    }
    // Features exist only from FeatureOptions::min_observations on.
    EXPECT_EQ(has[0] != 0, f + 1 >= FeatureOptions{}.min_observations) << f;
  }
}

TEST(TrackletFeatureTracker, FlappingTargetShowsBandPowerSteadyOneNot) {
  FeatureVector flap{}, steady{};
  bool has_flap = false, has_steady = false;
  RunTarget(6.0, 30, &flap, &has_flap);
  RunTarget(0.0, 30, &steady, &has_steady);
  ASSERT_TRUE(has_flap && has_steady);
  EXPECT_GT(flap[kAreaBandFraction], 0.7);
  EXPECT_GT(flap[kAreaBandAmplitude], 0.2);
  EXPECT_LT(steady[kAreaBandAmplitude], 0.01);
  EXPECT_LT(flap[kPolarity], -0.9);  // a dark target
  EXPECT_NEAR(steady[kStraightness], 1.0, 1e-6);
  EXPECT_NEAR(steady[kLogSpeed], std::log1p(60.0), 0.01);  // 2 px a frame at 30 fps
  EXPECT_EQ(steady[kEnteredFromEdge], 0.0);
  FeatureVector edge{};
  bool has_edge = false;
  RunTarget(0.0, 3, &edge, &has_edge);
  ASSERT_TRUE(has_edge);
  EXPECT_EQ(edge[kEnteredFromEdge], 1.0);
}

TEST(TrackletFeatureTracker, CandidatesWithoutATrackletHaveNoFeatures) {
  TrackletFeatureTracker tracker;
  std::vector<char> has;
  std::vector<FeatureVector> x;
  for (int f = 0; f < 20; ++f) {
    tracker.Process(SkyWithDisc(180, 60, 50, 50, 3), {Around(50, 50, 3)}, &has, &x);
    EXPECT_EQ(has[0], 0);
  }
  EXPECT_EQ(tracker.num_tracklets(), 0);
}

TEST(FeatureOptions, CheckNamesTheField) {
  FeatureOptions o;
  o.min_observations = 100;
  try {
    o.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_observations"), std::string::npos);
  }
}

}  // namespace
}  // namespace skywatch
