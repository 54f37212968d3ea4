#include "engine/calibration/lamp_spots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/error.h"

namespace skywatch {
namespace {

constexpr int kSize = 256;
constexpr double kFps = 10.0;

// The lamp's true pixel in frame k of camera c (a slow arc, different per camera).
Eigen::Vector2d LampAt(int c, std::int64_t k) {
  const double a = 0.05 * static_cast<double>(k) + c;
  return {128.3 + 60 * std::cos(a) + 10 * c, 127.6 + 50 * std::sin(a)};
}

// A Gaussian lamp (peak 200 over 20, sigma 2 px) in 1 grey level of noise;
// camera c misses the lamp in every frame k with k % 7 == c.
std::unique_ptr<FrameSource> LampSource(int c, std::int64_t frames) {
  auto rng = std::make_shared<std::mt19937_64>(c + 1);
  auto next = std::make_shared<std::int64_t>(0);
  auto grab = [=](std::chrono::milliseconds) {
    if (*next >= frames) return GrabResult::End();
    const std::int64_t k = (*next)++;
    cv::Mat img(kSize, kSize, CV_8U);
    std::normal_distribution<double> noise(0, 1.0);
    const Eigen::Vector2d p = LampAt(c, k);
    const bool visible = k % 7 != c;
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const double r2 = (x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y());
        const double v = 20 + (visible ? 200 * std::exp(-r2 / 8.0) : 0) + noise(*rng);
        img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
      }
    }
    Frame f;
    f.frame_id = k;
    f.time = SecondsToNs(k / kFps);
    f.image = img;
    return GrabResult::Of(std::move(f));
  };
  CallbackSourceOptions o;
  o.name = "lamp" + std::to_string(c);
  return std::make_unique<CallbackSource>(grab, o);
}

std::vector<LampSpotSource> Sources(std::int64_t frames, std::int64_t second_frames) {
  std::vector<LampSpotSource> s;
  s.push_back({"cam1", LampSource(0, frames), frames});
  s.push_back({"cam2", LampSource(1, second_frames), second_frames});
  return s;
}

TEST(ExtractLampSpots, FindsTheLampInEveryCameraWithProgress) {
  auto sources = Sources(40, 40);
  SpotExtractionOptions opt;
  opt.progress_every = 5;
  std::vector<SpotExtractionProgress> calls;
  opt.progress = [&](const SpotExtractionProgress& p) { calls.push_back(p); };
  const SpotExtractionResult r = ExtractLampSpots(sources, opt);
  EXPECT_FALSE(r.cancelled);
  ASSERT_EQ(r.cameras.size(), 2u);
  // cam1 misses k % 7 == 0 (6 of 40), cam2 k % 7 == 1 (6 of 40).
  EXPECT_EQ(r.cameras[0].frames, 40);
  EXPECT_EQ(r.cameras[0].spots, 34);
  EXPECT_EQ(r.cameras[1].spots, 34);
  ASSERT_EQ(r.spots.size(), 68u);
  double worst = 0;
  for (std::size_t i = 0; i < r.spots.size(); ++i) {
    const Observation2d& s = r.spots[i];
    if (i > 0) {
      EXPECT_LE(r.spots[i - 1].frame, s.frame);
    }
    const int c = s.camera == "cam1" ? 0 : 1;
    EXPECT_NE(s.frame % 7, c);
    EXPECT_NEAR(s.t, s.frame / kFps, 1e-9);
    worst = std::max(worst, (Eigen::Vector2d(s.x, s.y) - LampAt(c, s.frame)).norm());
  }
  EXPECT_LT(worst, 0.05);
  // Progress every 5 frame sets (8 calls) plus the final one; fractions rise to 1.
  ASSERT_EQ(calls.size(), 9u);
  for (std::size_t i = 1; i < calls.size(); ++i)
    EXPECT_GE(calls[i].fraction, calls[i - 1].fraction);
  EXPECT_NEAR(calls[0].fraction, 5.0 / 40, 1e-12);
  EXPECT_EQ(calls.back().fraction, 1.0);
  EXPECT_EQ(calls[1].cameras[0].frames, 10);
  std::size_t handed = 0;
  for (const auto& c : calls) handed += c.new_spots.size();
  EXPECT_EQ(handed, r.spots.size());
  EXPECT_EQ(calls[0].new_spots.size(), 8u);  // frames 0..4: one miss per camera
  ASSERT_TRUE(calls[1].cameras[1].last_spot);
  EXPECT_EQ(calls[1].cameras[1].last_spot->frame, 9);
}

TEST(ExtractLampSpots, StopsWhenCancelled) {
  auto sources = Sources(40, 40);
  std::atomic<bool> cancel{false};
  SpotExtractionOptions opt;
  opt.progress_every = 4;
  opt.cancel = &cancel;
  opt.progress = [&](const SpotExtractionProgress&) { cancel = true; };
  const SpotExtractionResult r = ExtractLampSpots(sources, opt);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.cameras[0].frames, 4);
  EXPECT_EQ(r.cameras[1].frames, 4);
}

TEST(ExtractLampSpots, SourcesOfDifferentLengthsAndAnEmptySource) {
  auto sources = Sources(20, 12);
  const SpotExtractionResult r = ExtractLampSpots(sources);
  EXPECT_EQ(r.cameras[0].frames, 20);
  EXPECT_EQ(r.cameras[1].frames, 12);
  EXPECT_TRUE(r.cameras[1].ended);

  auto empty = Sources(20, 0);
  try {
    ExtractLampSpots(empty);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cam2 (lamp1): no frame could be decoded");
  }
}

}  // namespace
}  // namespace skywatch
