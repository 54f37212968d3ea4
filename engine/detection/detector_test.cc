#include "engine/detection/detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/core/error.h"

namespace skywatch {
namespace {

// A sky: smooth vertical gradient plus Gaussian noise.
cv::Mat Sky(int w, int h, std::mt19937& rng, double noise = 2.0, double offset = 0.0) {
  cv::Mat img(h, w, CV_8UC1);
  std::normal_distribution<double> n(0.0, noise);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(170 + 0.1 * y + offset + n(rng));
    }
  }
  return img;
}

// A dark quadcopter: body plus four rotor discs separated by gaps, drawn
// at sub-pixel position (cx, cy) with 4x supersampling.
void DrawDrone(cv::Mat* img, double cx, double cy, double darkness = 90) {
  constexpr int kSuper = 4;
  auto inside = [&](double x, double y) {
    const double dx = x - cx, dy = y - cy;
    if (std::abs(dx) <= 2.0 && std::abs(dy) <= 2.0) return true;  // body
    for (double sx : {-6.0, 6.0}) {
      for (double sy : {-6.0, 6.0}) {
        if (std::hypot(dx - sx, dy - sy) <= 2.0) return true;  // rotors
      }
    }
    return false;
  };
  for (int y = static_cast<int>(cy) - 10; y <= static_cast<int>(cy) + 10; ++y) {
    for (int x = static_cast<int>(cx) - 10; x <= static_cast<int>(cx) + 10; ++x) {
      int hits = 0;
      for (int j = 0; j < kSuper; ++j) {
        for (int i = 0; i < kSuper; ++i) {
          hits += inside(x - 0.5 + (i + 0.5) / kSuper, y - 0.5 + (j + 0.5) / kSuper);
        }
      }
      auto& p = img->at<std::uint8_t>(y, x);
      p = cv::saturate_cast<std::uint8_t>(p - darkness * hits / (kSuper * kSuper));
    }
  }
}

TEST(DetectorOptions, CheckNamesTheField) {
  DetectorOptions o;
  EXPECT_NO_THROW(o.Check());
  o.median_size = 4;
  try {
    o.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("median_size"), std::string::npos);
  }
  o = DetectorOptions{};
  o.vibe.num_samples = 0;
  EXPECT_THROW(Detector{o}, std::invalid_argument);
}

TEST(Detector, OneCandidatePerDroneWithSubPixelCentre) {
  std::mt19937 rng(7);
  Detector detector;
  EXPECT_TRUE(detector.Process(Sky(200, 160, rng)).empty());  // initialisation
  int reported = 0;
  for (int i = 1; i < 40; ++i) {
    const double cx = 40.3 + 2.7 * i, cy = 60.6 + 0.9 * i;
    cv::Mat frame = Sky(200, 160, rng);
    DrawDrone(&frame, cx, cy);
    const auto c = detector.Process(frame);
    if (i < 4) continue;                       // warm-up and temporal confirmation
    ASSERT_EQ(c.size(), 1u) << "frame " << i;  // body and rotors merged
    ++reported;
    EXPECT_NEAR(c[0].x, cx, 0.25) << i;
    EXPECT_NEAR(c[0].y, cy, 0.25) << i;
    EXPECT_NEAR(c[0].w, 17, 2) << i;
    EXPECT_NEAR(c[0].h, 17, 2) << i;
    EXPECT_GT(c[0].area, 40);
    EXPECT_GT(c[0].score, 5);
  }
  EXPECT_EQ(reported, 36);
  EXPECT_EQ(detector.stats().reinitializations, 0);
}

TEST(Detector, MaskedPixelsAreIgnoredAndWrongMaskSizeIsInputError) {
  std::mt19937 rng(8);
  Detector detector;
  cv::Mat mask(160, 200, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 100, 160)).setTo(0);  // left half ignored
  detector.SetMask(mask);
  detector.Process(Sky(200, 160, rng));
  int left = 0, right = 0;
  for (int i = 1; i < 30; ++i) {
    cv::Mat frame = Sky(200, 160, rng);
    DrawDrone(&frame, 40 + i, 50);   // inside the ignored half
    DrawDrone(&frame, 150, 60 + i);  // visible
    for (const auto& c : detector.Process(frame)) (c.x < 100 ? left : right)++;
  }
  EXPECT_EQ(left, 0);
  EXPECT_GE(right, 25);

  Detector other;
  other.SetMask(cv::Mat(100, 100, CV_8UC1, cv::Scalar(255)));
  EXPECT_THROW(other.Process(Sky(200, 160, rng)), InputError);
  EXPECT_THROW(other.SetMask(cv::Mat(10, 10, CV_16UC1)), InputError);
}

TEST(Detector, GlobalIlluminationChangeReinitialisesInsteadOfFlooding) {
  std::mt19937 rng(9);
  Detector detector;
  detector.Process(Sky(200, 160, rng));
  for (int i = 1; i < 10; ++i) detector.Process(Sky(200, 160, rng));
  // Auto exposure jumps by 40 grey levels (> R): without handling, the whole
  // image would be foreground.
  int after = 0;
  for (int i = 10; i < 30; ++i) {
    cv::Mat frame = Sky(200, 160, rng, 2.0, -40.0);
    DrawDrone(&frame, 60 + 2 * i, 80);
    const auto c = detector.Process(frame);
    EXPECT_LE(c.size(), 1u) << i;
    after += static_cast<int>(c.size());
  }
  EXPECT_EQ(detector.stats().reinitializations, 1);
  EXPECT_GE(after, 14);  // back within warm-up + confirmation
}

TEST(Detector, GhostOfAnObjectInTheFirstFrameIsSuppressed) {
  // The drone is in the first frame and flies away: its first place would be
  // a ghost in plain ViBe for dozens of frames. With the start-up bootstrap
  // (a small object of the first frame is not put in the model) there is no
  // ghost at all and the drone is reported from frame 1 (two hits of the
  // temporal filter: its first-frame place, an object of the bootstrap, and
  // frame 1, where it has moved); with the paper's initialisation the ghost
  // test has to find and absorb the ghost.
  for (const bool bootstrap : {true, false}) {
    std::mt19937 rng(10);
    DetectorOptions o;
    if (!bootstrap) o.vibe.bootstrap_window_px = 0;
    Detector detector(o);
    cv::Mat first = Sky(200, 160, rng);
    DrawDrone(&first, 50, 50);
    detector.Process(first);
    int first_report = -1;
    for (int i = 1; i < 40; ++i) {
      const double cx = 50 + 3 * i, cy = 50 + 2 * i;
      cv::Mat frame = Sky(200, 160, rng);
      DrawDrone(&frame, cx, cy);
      const auto candidates = detector.Process(frame);
      if (!bootstrap) continue;
      for (const auto& c : candidates) {
        // Until the drone (16 px across) has left its first-frame place
        // the pixels still covering it are not foreground (they match the
        // first frame): the centre is then off by up to 5 px.
        const double off = std::hypot(c.x - cx, c.y - cy);
        EXPECT_LT(off, i < 5 ? 6.0 : 1.5) << "frame " << i << ": " << c.x << "," << c.y;
        EXPECT_TRUE(off < std::hypot(c.x - 50, c.y - 50))
            << "ghost reported at frame " << i << ": " << c.x << "," << c.y;
        if (first_report < 0) first_report = i;
      }
    }
    if (bootstrap) {
      EXPECT_EQ(first_report, 1);
      EXPECT_EQ(detector.stats().ghosts, 0);
    } else {
      EXPECT_GE(detector.stats().ghosts, 1);
    }
  }
}

TEST(Detector, FirstFrameObjectsThatStayAreNeverReportedOnlyTheOneThatMoves) {
  // The first frame's small objects are the temporal filter's first hits:
  // the drone that flies off is reported from frame 1, the twelve static
  // lights of the same frame (and speckles that flicker on beside nothing)
  // never are.
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> ux(10, 190), uy(10, 150);
  std::vector<cv::Point> lights;
  for (int k = 0; k < 12; ++k) lights.emplace_back(ux(rng), uy(rng));
  auto draw_lights = [&](cv::Mat* frame) {
    for (const cv::Point& p : lights) cv::circle(*frame, p, 1, cv::Scalar(120), cv::FILLED);
  };
  Detector detector;
  cv::Mat first = Sky(200, 160, rng);
  draw_lights(&first);
  DrawDrone(&first, 100, 20);
  EXPECT_TRUE(detector.Process(first).empty());
  int on_drone = 0, first_report = -1;
  long elsewhere = 0;
  for (int i = 1; i < 40; ++i) {
    cv::Mat frame = Sky(200, 160, rng);
    draw_lights(&frame);
    const double cx = 100, cy = 20 + 3 * i;
    DrawDrone(&frame, cx, cy);
    cv::circle(frame, cv::Point(ux(rng), uy(rng)), 2, cv::Scalar(60), cv::FILLED);
    for (const auto& c : detector.Process(frame)) {
      if (std::hypot(c.x - cx, c.y - cy) < 6.0) {
        ++on_drone;
        if (first_report < 0) first_report = i;
      } else {
        ++elsewhere;
      }
    }
  }
  EXPECT_EQ(first_report, 1);
  EXPECT_GE(on_drone, 37);
  EXPECT_LE(elsewhere, 1);  // a chance alignment of a speckle at most
}

TEST(Detector, ADroneThatFliesInAndHoversStaysFoundAnObjectThatAppearsStillMelts) {
  // A drone flies in and hovers for 250 frames (a recovery's end of approach):
  // with the hold it is found throughout; with the model's absorption alone
  // (hold_frames = 0) it melts into the background after about
  // absorb_after_frames. A blob that appears and never moves (a light
  // switched on) melts either way.
  for (const int hold_frames : {900, 0}) {
    std::mt19937 rng(13);
    DetectorOptions o;
    o.temporal.hold_frames = hold_frames;
    Detector detector(o);
    detector.Process(Sky(200, 160, rng));
    int hovering = 0, lamp = 0, lamp_late = 0;
    for (int i = 1; i < 300; ++i) {
      cv::Mat frame = Sky(200, 160, rng);
      const double cx = 30 + 2.0 * std::min(i, 50), cy = 50;
      DrawDrone(&frame, cx, cy);
      if (i >= 20) cv::circle(frame, cv::Point(150, 130), 2, cv::Scalar(60), cv::FILLED);
      for (const auto& c : detector.Process(frame)) {
        if (i >= 50 && std::hypot(c.x - cx, c.y - cy) < 3.0) ++hovering;
        if (std::hypot(c.x - 150, c.y - 130) < 3.0) {
          ++lamp;
          if (i >= 200) ++lamp_late;
        }
      }
    }
    SCOPED_TRACE("hold_frames " + std::to_string(hold_frames));
    if (hold_frames > 0) {
      EXPECT_GE(hovering, 248);
    } else {
      EXPECT_LE(hovering, 160);
    }
    EXPECT_GT(lamp, 20);  // found while it is new
    EXPECT_EQ(lamp_late, 0);
  }
}

TEST(Detector, RandomNoiseBlobsAreRejected) {
  // Single-frame speckles at random places (sensor flicker, leaves): no
  // temporal persistence, nothing reported.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> ux(10, 190), uy(10, 150);
  Detector detector;
  detector.Process(Sky(200, 160, rng));
  long reported = 0;
  for (int i = 1; i < 60; ++i) {
    cv::Mat frame = Sky(200, 160, rng);
    for (int k = 0; k < 3; ++k) {
      cv::circle(frame, cv::Point(ux(rng), uy(rng)), 2, cv::Scalar(60), cv::FILLED);
    }
    reported += static_cast<long>(detector.Process(frame).size());
  }
  // At most a chance alignment or two among 177 random blobs.
  EXPECT_LE(reported, 2);
  EXPECT_GT(detector.stats().unconfirmed, 100);
}

// A target of 1.2 x 1.2 px (a far drone; docs/detection.md "Point targets")
// drawn with its area's share of `darkness` on each pixel it covers.
void DrawPoint(cv::Mat* img, double cx, double cy, double darkness) {
  constexpr double kHalf = 0.6;
  for (int y = static_cast<int>(cy) - 2; y <= static_cast<int>(cy) + 2; ++y) {
    for (int x = static_cast<int>(cx) - 2; x <= static_cast<int>(cx) + 2; ++x) {
      const double ox =
          std::max(0.0, std::min(x + 0.5, cx + kHalf) - std::max(x - 0.5, cx - kHalf));
      const double oy =
          std::max(0.0, std::min(y + 0.5, cy + kHalf) - std::max(y - 0.5, cy - kHalf));
      auto& p = img->at<std::uint8_t>(y, x);
      p = cv::saturate_cast<std::uint8_t>(p - darkness * ox * oy);
    }
  }
}

TEST(Detector, PointTargetsFindAOneOrTwoPixelMoverTheMedianRemovesNotAStillSpeck) {
  // A far drone of 1-2 px, 35 grey levels dark, flying 3 px a frame across
  // a sky with noise 2, and a speck as dark that appears at frame 20 and
  // stays (a dead pixel, dust): the 3x3 median removes both; the point path
  // finds the drone and keeps the speck out, which is foreground until
  // the model absorbs it but did not change from frame to frame.
  auto run = [](bool points, int* found, int* on_speck, long* restored) {
    std::mt19937 rng(5);
    DetectorOptions o;
    o.vibe.adaptive_radius = true;
    o.point_targets.enabled = points;
    Detector detector(o);
    *found = *on_speck = 0;
    for (int i = 0; i < 200; ++i) {
      cv::Mat frame = Sky(200, 160, rng);
      if (i >= 20) DrawPoint(&frame, 150.3, 120.4, 35);
      const double x = 20.0 + 2.9 * (i % 55), y = 40.0 + 0.37 * (i % 55);
      DrawPoint(&frame, x, y, 35);
      for (const Candidate& c : detector.Process(frame)) {
        if (std::hypot(c.x - x, c.y - y) < 2.0) ++*found;
        if (std::hypot(c.x - 150.3, c.y - 120.4) < 3.0) ++*on_speck;
      }
    }
    *restored = detector.stats().point_targets;
  };
  int found = 0, on_speck = 0;
  long restored = 0;
  run(false, &found, &on_speck, &restored);
  EXPECT_LE(found, 20);
  EXPECT_EQ(on_speck, 0);
  EXPECT_EQ(restored, 0);
  run(true, &found, &on_speck, &restored);
  EXPECT_GE(found, 180);  // of 200 frames: all but each pass's first few
  EXPECT_EQ(on_speck, 0);
  EXPECT_GT(restored, 180);
}

TEST(Detector, ColourFrames) {
  // A drone that differs only in hue from the sky is found in colour mode.
  cv::Mat sky(120, 160, CV_8UC3, cv::Scalar(220, 160, 120));  // BGR sky blue
  Detector detector;
  detector.Process(sky);
  int found = 0;
  for (int i = 1; i < 20; ++i) {
    cv::Mat frame = sky.clone();
    cv::circle(frame, cv::Point(40 + 2 * i, 60), 3, cv::Scalar(120, 160, 220), cv::FILLED);
    const auto c = detector.Process(frame);
    if (!c.empty()) {
      ++found;
      EXPECT_NEAR(c[0].x, 40 + 2 * i, 0.5);
    }
  }
  EXPECT_GE(found, 15);
}

TEST(Detector, RejectsEmptyFramesAndSizeChanges) {
  Detector detector;
  EXPECT_THROW(detector.Process(cv::Mat()), InputError);
  detector.Process(cv::Mat(50, 60, CV_8UC1, cv::Scalar(100)));
  EXPECT_THROW(detector.Process(cv::Mat(50, 61, CV_8UC1, cv::Scalar(100))), InputError);
  EXPECT_THROW(detector.Process(cv::Mat(50, 60, CV_32FC1, cv::Scalar(1))), InputError);
}

}  // namespace
}  // namespace skywatch
