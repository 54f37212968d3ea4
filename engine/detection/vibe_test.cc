#include "engine/detection/vibe.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#ifdef __linux__
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace skywatch {
namespace {

// A textured static background with Gaussian noise.
cv::Mat Background(int w, int h, std::mt19937& rng, double noise) {
  cv::Mat img(h, w, CV_8UC1);
  std::normal_distribution<double> n(0.0, noise);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double v = 120 + 40 * std::sin(x * 0.05) * std::cos(y * 0.07) + n(rng);
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return img;
}

TEST(VibeOptions, CheckNamesTheField) {
  VibeOptions o;
  EXPECT_NO_THROW(o.Check());
  o.min_matches = 30;
  try {
    o.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_matches"), std::string::npos);
  }
  o = VibeOptions{};
  o.radius = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

TEST(Vibe, StaticNoisySceneIsBackgroundAndMovingSquareIsForeground) {
  std::mt19937 rng(3);
  Vibe vibe;
  vibe.Initialize(Background(160, 120, rng, 3.0));
  cv::Mat fg;
  for (int i = 0; i < 30; ++i) {
    cv::Mat frame = Background(160, 120, rng, 3.0);
    const int x = 20 + 3 * i, y = 50;
    cv::rectangle(frame, cv::Rect(x, y, 8, 8), cv::Scalar(10), cv::FILLED);
    vibe.Apply(frame, &fg);
    // The square is foreground, everything well away from it background.
    EXPECT_EQ(cv::countNonZero(fg(cv::Rect(x, y, 8, 8))), 64) << i;
    cv::Mat outside = fg.clone();
    cv::rectangle(outside, cv::Rect(x - 2, y - 2, 12, 12), cv::Scalar(0), cv::FILLED);
    EXPECT_LE(cv::countNonZero(outside), 3) << i;  // noise at 3 sigma < R
  }
}

TEST(Vibe, ColourInputUsesAllChannels) {
  // A target that differs from the background only in hue (same grey level).
  cv::Mat bg(60, 80, CV_8UC3, cv::Scalar(200, 100, 100));
  Vibe vibe;
  vibe.Initialize(bg);
  cv::Mat frame = bg.clone();
  cv::rectangle(frame, cv::Rect(30, 20, 6, 6), cv::Scalar(100, 100, 200), cv::FILLED);
  cv::Mat fg;
  vibe.Apply(frame, &fg);
  EXPECT_EQ(cv::countNonZero(fg(cv::Rect(30, 20, 6, 6))), 36);
  EXPECT_EQ(cv::countNonZero(fg), 36);
  EXPECT_NEAR(vibe.BackgroundMean(10, 10, 0), 200.0, 1e-6);
  EXPECT_NEAR(vibe.BackgroundMean(10, 10, 2), 100.0, 1e-6);
}

TEST(Vibe, GhostOfAnObjectPresentAtInitialisationDissolves) {
  // The first frame contains an object that then leaves: its place is a
  // ghost (foreground) until the conservative update with spatial
  // propagation and the absorption of long-lived foreground eat it.
  cv::Mat bg(80, 80, CV_8UC1, cv::Scalar(150));
  cv::Mat first = bg.clone();
  cv::rectangle(first, cv::Rect(30, 30, 10, 10), cv::Scalar(40), cv::FILLED);
  VibeOptions o;
  o.absorb_after_frames = 60;
  o.bootstrap_window_px = 0;  // the paper's initialisation (the bootstrap: below)
  Vibe vibe(o);
  vibe.Initialize(first);
  cv::Mat fg;
  vibe.Apply(bg, &fg);
  // The ghost: its 8x8 interior (the rim's samples, drawn from the 3x3
  // neighbourhood at initialisation, partly hold the background already).
  EXPECT_EQ(cv::countNonZero(fg(cv::Rect(31, 31, 8, 8))), 64);
  EXPECT_EQ(cv::countNonZero(fg(cv::Rect(30, 30, 10, 10))), cv::countNonZero(fg));
  for (int i = 0; i < 150; ++i) vibe.Apply(bg, &fg);
  EXPECT_EQ(cv::countNonZero(fg), 0);
}

TEST(Vibe, WithoutUpdatesTheGhostStays) {
  cv::Mat bg(80, 80, CV_8UC1, cv::Scalar(150));
  cv::Mat first = bg.clone();
  cv::rectangle(first, cv::Rect(30, 30, 10, 10), cv::Scalar(40), cv::FILLED);
  VibeOptions o;
  o.absorb_after_frames = 0;
  o.propagate = false;
  o.subsampling = 256;
  o.bootstrap_window_px = 0;
  Vibe vibe(o);
  vibe.Initialize(first);
  cv::Mat fg;
  for (int i = 0; i < 50; ++i) vibe.Apply(bg, &fg);
  EXPECT_GE(cv::countNonZero(fg), 64);
}

// A noisy sky (smooth gradient) with a small dark square at (x, y).
cv::Mat SkyWithSquare(std::mt19937& rng, int x, int y, int side = 4) {
  cv::Mat img(80, 100, CV_8UC1);
  std::normal_distribution<double> n(0.0, 2.0);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      img.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(150 + 0.2 * r + n(rng));
    }
  }
  if (side > 0) cv::rectangle(img, cv::Rect(x, y, side, side), cv::Scalar(110), cv::FILLED);
  return img;
}

TEST(Vibe, BootstrapKeepsAFirstFrameObjectOutOfTheModel) {
  // A 4x4 object in the first frame moving 1 px a frame: with the paper's
  // initialisation its place and the 3x3-sampled rim around it are in the
  // model, so it is not foreground until it has left both, and its first
  // place stays a ghost; with the bootstrap it is foreground at once except
  // where it still covers its first-frame pixels, and leaves no ghost.
  for (const bool bootstrap : {false, true}) {
    std::mt19937 rng(3);
    VibeOptions o;
    o.bootstrap_window_px = bootstrap ? 15 : 0;
    Vibe vibe(o);
    vibe.Initialize(SkyWithSquare(rng, 40, 30));
    EXPECT_EQ(vibe.bootstrapped_pixels(), bootstrap ? 16 : 0);
    cv::Mat fg;
    vibe.Apply(SkyWithSquare(rng, 41, 30), &fg);
    // The column it entered (without the bootstrap: in the 3x3-sampled rim).
    EXPECT_EQ(cv::countNonZero(fg(cv::Rect(44, 30, 1, 4))), bootstrap ? 4 : 0);
    vibe.Apply(SkyWithSquare(rng, 42, 30), &fg);
    if (bootstrap) {
      EXPECT_EQ(cv::countNonZero(fg(cv::Rect(44, 30, 2, 4))), 8);
    } else {
      EXPECT_EQ(cv::countNonZero(fg(cv::Rect(44, 30, 1, 4))), 0);
    }
    // The columns it left: a ghost without the bootstrap, sky with it.
    if (bootstrap) {
      EXPECT_EQ(cv::countNonZero(fg(cv::Rect(40, 30, 2, 4))), 0);
    } else {
      EXPECT_GE(cv::countNonZero(fg(cv::Rect(40, 30, 2, 4))), 2);
    }
    // Nothing else anywhere.
    EXPECT_EQ(cv::countNonZero(fg), cv::countNonZero(fg(cv::Rect(40, 30, 6, 4))));
  }
}

TEST(Vibe, BootstrapLearnsStaticSmallObjects) {
  // A small static object (texture, a parked drone) is never foreground:
  // during the bootstrap it matches its first-frame value (and, counted as
  // background, updates its samples), after it it is in the model.
  std::mt19937 rng(4);
  VibeOptions o;
  o.bootstrap_frames = 5;
  Vibe vibe(o);
  vibe.Initialize(SkyWithSquare(rng, 20, 20));
  EXPECT_EQ(vibe.bootstrapped_pixels(), 16);
  cv::Mat fg;
  for (int i = 0; i < 30; ++i) {
    vibe.Apply(SkyWithSquare(rng, 20, 20), &fg);
    ASSERT_EQ(cv::countNonZero(fg), 0) << "frame " << i + 1;
  }
  for (int y = 20; y < 24; ++y) {
    for (int x = 20; x < 24; ++x) {
      const auto samples = vibe.Samples(x, y);
      EXPECT_GE(std::count(samples.begin(), samples.end(), 110), o.min_matches) << x << "," << y;
    }
  }
}

TEST(Vibe, BackgroundUpdatesFollowSlowDrift) {
  // Slow brightness drift, one grey level every 16 frames (R = 20 levels in
  // 320 frames, about the time in which the conservative updates and their
  // propagation refresh most samples): the model keeps up, apart from a few
  // per cent of pixels whose random updates happened to be rare (ViBe's
  // conservative update is slow by design; global jumps are handled by the
  // detector's re-initialisation).
  cv::Mat fg;
  Vibe vibe;
  vibe.Initialize(cv::Mat(64, 64, CV_8UC1, cv::Scalar(50)));
  for (int i = 0; i < 480; ++i) {
    vibe.Apply(cv::Mat(64, 64, CV_8UC1, cv::Scalar(50 + i / 16)), &fg);
    ASSERT_LE(cv::countNonZero(fg), 64 * 64 / 40) << i;
  }
}

TEST(Vibe, SpansBoundTheForegroundAndTheCountIsExact) {
  std::mt19937 rng(4);
  const cv::Mat bg = Background(160, 120, rng, 2.0);
  Vibe vibe;
  vibe.Initialize(bg);
  cv::Mat copy;
  for (int i = 0; i < 8; ++i) {
    cv::Mat f = bg.clone();
    cv::circle(f, cv::Point(20 + 15 * i, 30 + 8 * i), 4, cv::Scalar(250), cv::FILLED);
    vibe.Apply(f, &copy);
    const cv::Mat& fg = vibe.foreground();
    EXPECT_EQ(cv::countNonZero(copy != fg), 0);
    EXPECT_EQ(vibe.foreground_count(), cv::countNonZero(fg));
    EXPECT_GT(vibe.foreground_count(), 20);
    ASSERT_EQ(vibe.foreground_spans().size(), 120u);
    for (int y = 0; y < 120; ++y) {
      const RowSpan s = vibe.foreground_spans()[y];
      for (int x = 0; x < 160; ++x) {
        if (fg.at<std::uint8_t>(y, x)) {
          ASSERT_TRUE(x >= s.begin && x < s.end) << x << "," << y << " frame " << i;
        }
      }
    }
  }
}

// The adaptive radius: a calm pixel gets a small R, a noisy one a large R;
// the row-wise refresh (sorting network) equals the per-pixel definition
// RadiusFromSigma(NoiseSigma) everywhere; a faint target invisible at the
// paper's R = 20 is foreground with it.
TEST(Vibe, AdaptiveRadiusFollowsEachPixelsNoise) {
  std::mt19937 rng(5);
  std::normal_distribution<double> calm(0.0, 1.5), noisy(0.0, 8.0);
  auto frame = [&]() {
    cv::Mat img(40, 80, CV_8UC1);
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const double n = x < 40 ? calm(rng) : noisy(rng);
        img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(120 + n);
      }
    }
    return img;
  };
  VibeOptions o;
  o.adaptive_radius = true;
  o.radius_refresh_frames = 1;  // every row refreshed each frame: exact
  Vibe vibe(o);
  vibe.Initialize(frame());
  for (int i = 0; i < 40; ++i) vibe.Apply(frame());
  int calm_sum = 0, noisy_sum = 0;
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 80; ++x) {
      ASSERT_EQ(vibe.Radius(x, y), vibe.RadiusFromSigma(vibe.NoiseSigma(x, y))) << x << "," << y;
      (x < 40 ? calm_sum : noisy_sum) += vibe.Radius(x, y);
    }
  }
  const double calm_r = calm_sum / 1600.0, noisy_r = noisy_sum / 1600.0;
  EXPECT_LE(calm_r, 7.0);  // 4 x 1.5 = 6, floor 6
  EXPECT_GE(calm_r, 6.0);
  // 4 x 8 = 32, capped at 20; per-pixel estimates vary, and the conservative
  // update keeps only values that matched, which narrows the samples (14.9
  // since every pixel is updated, "Update draws" in docs/detection.md).
  EXPECT_GE(noisy_r, 14.0);
  // A 12-level spot on the calm side: foreground; at the fixed R = 20 not.
  cv::Mat f = frame();
  f.at<std::uint8_t>(20, 20) = 132;
  VibeOptions fixed_o;
  Vibe fixed(fixed_o);
  fixed.Initialize(frame());
  for (int i = 0; i < 5; ++i) fixed.Apply(frame());
  vibe.Apply(f);
  fixed.Apply(f);
  EXPECT_TRUE(vibe.foreground().at<std::uint8_t>(20, 20));
  EXPECT_FALSE(fixed.foreground().at<std::uint8_t>(20, 20));
}

TEST(Vibe, RefreshedRadiusEqualsTheDefinitionRightAfterInitialisation) {
  std::mt19937 rng(9);
  VibeOptions o;
  o.adaptive_radius = true;
  Vibe vibe(o);
  vibe.Initialize(Background(64, 48, rng, 4.0));
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      ASSERT_EQ(vibe.Radius(x, y), vibe.RadiusFromSigma(vibe.NoiseSigma(x, y))) << x << "," << y;
    }
  }
}

// Stale samples in a minority (a quarter of the 3x3 neighbourhood the
// samples are drawn from holds another value) move neither the median
// background nor the robust noise, where the mean moves.
TEST(Vibe, MedianAndNoiseIgnoreAMinorityOfStaleSamples) {
  cv::Mat img(10, 10, CV_8UC1, cv::Scalar(100));
  img.at<std::uint8_t>(4, 4) = 160;
  img.at<std::uint8_t>(6, 6) = 160;
  VibeOptions o;
  o.adaptive_radius = true;
  o.bootstrap_window_px = 0;  // the stale samples come from the initialisation
  Vibe vibe(o);
  vibe.Initialize(img);
  const auto samples = vibe.Samples(5, 5);
  const auto stale = std::count(samples.begin(), samples.end(), 160);
  ASSERT_GE(stale, 2);
  ASSERT_LT(stale, 10);
  EXPECT_GT(vibe.BackgroundMean(5, 5), 105.0f);
  EXPECT_FLOAT_EQ(vibe.BackgroundMedian(5, 5), 100.0f);
  EXPECT_FLOAT_EQ(vibe.NoiseSigma(5, 5), 0.0f);
  EXPECT_EQ(vibe.Radius(5, 5), o.min_radius);
}

TEST(Vibe, RejectsAFrameOfAnotherSize) {
  Vibe vibe;
  vibe.Initialize(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
  cv::Mat fg;
  EXPECT_THROW(vibe.Apply(cv::Mat(10, 11, CV_8UC1, cv::Scalar(0)), &fg), std::invalid_argument);
  EXPECT_THROW(vibe.Initialize(cv::Mat()), std::invalid_argument);
}

#ifdef __linux__
// The segmentation reads a frame's own rows, w pixels each: a frame whose
// last byte is the last byte before an inaccessible page is classified like
// its copy (a read past the row would fault). 100 columns: a partial chunk.
TEST(Vibe, ReadsNoPixelPastTheFramesRows) {
  std::mt19937 rng(11);
  const int w = 100, h = 8;
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  void* region =
      mmap(nullptr, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(region, MAP_FAILED);
  auto* bytes = static_cast<std::uint8_t*>(region);
  ASSERT_EQ(mprotect(bytes + page, page, PROT_NONE), 0);
  for (const bool adaptive : {false, true}) {
    VibeOptions options;
    options.adaptive_radius = adaptive;
    Vibe guarded(options), plain(options);
    const cv::Mat first = Background(w, h, rng, 2.0);
    guarded.Initialize(first);
    plain.Initialize(first);
    for (int i = 0; i < 12; ++i) {
      cv::Mat frame = Background(w, h, rng, 2.0);
      cv::rectangle(frame, cv::Rect((7 * i) % (w - 6), 2, 6, 4), cv::Scalar(250), cv::FILLED);
      cv::Mat at_guard(h, w, CV_8UC1, bytes + page - static_cast<std::size_t>(w) * h);
      frame.copyTo(at_guard);
      guarded.Apply(at_guard);
      plain.Apply(frame);
      EXPECT_EQ(cv::norm(guarded.foreground(), plain.foreground(), cv::NORM_INF), 0.0);
      EXPECT_EQ(guarded.foreground_count(), plain.foreground_count());
    }
    EXPECT_GT(plain.foreground_count(), 0);
  }
  munmap(region, 2 * page);
}
#endif

}  // namespace
}  // namespace skywatch
