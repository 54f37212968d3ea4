#include "engine/calibration/spot_extractor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace skywatch {
namespace {

struct Spot {
  double x0, y0, amplitude, sigma_x, sigma_y, background;
};

double Intensity(const Spot& s, double x, double y) {
  const double dx = (x - s.x0) / s.sigma_x, dy = (y - s.y0) / s.sigma_y;
  return s.background + s.amplitude * std::exp(-0.5 * (dx * dx + dy * dy));
}

// Pixels sampled at their centres, plus white Gaussian noise.
cv::Mat Render(const Spot& s, int w, int h, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, noise);
  cv::Mat img(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<float>(y, x) = static_cast<float>(Intensity(s, x, y) + g(rng));
  return img;
}

// Cramer-Rao bound of the x centre for a Gaussian spot in white noise:
// 1/sqrt(sum_pixels (dI/dx0)^2 / noise^2). The centre is decoupled from the
// amplitude, width and background by the spot's symmetry, so this is the
// bound with those unknown too.
double CramerRaoX(const Spot& s, int w, int h, double noise) {
  double info = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double d = (Intensity(s, x, y) - s.background) * (x - s.x0) / (s.sigma_x * s.sigma_x);
      info += d * d;
    }
  }
  return noise / std::sqrt(info);
}

struct Accuracy {
  double rms_x = 0, crb_x = 0;
};

Accuracy Measure(double snr, CentreCombine combine, double sigma_x, double sigma_y, int trials,
                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const int size = 25;
  SpotCentreOptions opt;
  opt.combine = combine;
  double sq = 0, crb_sq = 0;
  int n = 0;
  for (int t = 0; t < trials; ++t) {
    Spot s{12 + u(rng), 12 + u(rng), 200.0, sigma_x, sigma_y, 20.0};
    const double noise = s.amplitude / snr;
    const cv::Mat img = Render(s, size, size, noise, rng);
    const auto c = LocateSpotCentre(img, cv::Rect(0, 0, size, size), opt);
    EXPECT_TRUE(c.has_value());
    if (!c) continue;
    sq += (c->centre.x() - s.x0) * (c->centre.x() - s.x0);
    crb_sq += std::pow(CramerRaoX(s, size, size, noise), 2);
    ++n;
  }
  return {std::sqrt(sq / n), std::sqrt(crb_sq / n)};
}

TEST(SpotCentre, CramerRaoBoundMatchesTheIssuesRuleOfThumb) {
  // ~0.8 x noise / amplitude px for a unit-sigma Gaussian spot.
  const Spot s{12.3, 11.8, 100.0, 1.0, 1.0, 0.0};
  EXPECT_NEAR(CramerRaoX(s, 25, 25, 1.0) * 100.0, std::sqrt(2 / M_PI), 0.01);
}

TEST(SpotCentre, NearCramerRaoAtHighAndLowSnr) {
  for (double sigma : {1.5, 2.5}) {
    for (double snr : {25.0, 50.0, 10.0}) {
      const Accuracy med = Measure(snr, CentreCombine::kMedian, sigma, sigma * 0.8, 400, 7);
      const Accuracy mean = Measure(snr, CentreCombine::kMean, sigma, sigma * 0.8, 400, 7);
      std::printf("sigma %.1f px, SNR %4.0f: CRB %.4f px, median %.4f (%.2fx), mean %.4f (%.2fx)\n",
                  sigma, snr, med.crb_x, med.rms_x, med.rms_x / med.crb_x, mean.rms_x,
                  mean.rms_x / mean.crb_x);
      // The default (mean) meets the issue's bounds.
      EXPECT_LE(mean.rms_x, (snr >= 25 ? 1.2 : 1.5) * mean.crb_x) << sigma << " " << snr;
      EXPECT_LE(med.rms_x, (snr >= 25 ? 1.35 : 1.5) * med.crb_x) << sigma << " " << snr;
    }
  }
}

// A NIR frame with the lamp and interfering lights: a brighter light that
// never moves, a lit window (too big), a streak (too elongated).
TEST(SpotExtractor, FollowsTheLampAndRejectsInterferingLights) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 3.0);
  SpotExtractor extractor;
  int found = 0, missing_ok = 0;
  double max_err = 0;
  for (int f = 0; f < 200; ++f) {
    cv::Mat img(240, 320, CV_32F);
    const Spot lamp{40.0 + 1.3 * f, 60.0 + 0.6 * f, 180.0, 1.8, 1.5, 15.0};
    const Spot still{250.3, 40.7, 230.0, 1.6, 1.6, 0.0};
    const bool lamp_visible = f < 120 || f >= 130;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        double v = 15.0 + g(rng);
        if (std::abs(x - still.x0) < 12 && std::abs(y - still.y0) < 12) v += Intensity(still, x, y);
        if (lamp_visible && std::abs(x - lamp.x0) < 12 && std::abs(y - lamp.y0) < 12)
          v += Intensity(lamp, x, y) - lamp.background;
        if (x >= 100 && x < 160 && y >= 170 && y < 235) v += 150;  // window
        if (x >= 20 && x < 60 && y >= 200 && y < 203) v += 150;    // streak
        img.at<float>(y, x) = static_cast<float>(std::min(v, 255.0));
      }
    }
    cv::Mat img8;
    img.convertTo(img8, CV_8U);
    const auto spot = extractor.Process(img8);
    if (f < 60) continue;  // the still light is learnt as such meanwhile
    if (!lamp_visible) {
      missing_ok += !spot.has_value();
      continue;
    }
    ASSERT_TRUE(spot.has_value()) << f;
    const double err = (spot->centre - Eigen::Vector2d(lamp.x0, lamp.y0)).norm();
    max_err = std::max(max_err, err);
    found += err < 0.2;
  }
  EXPECT_EQ(found, 130);
  EXPECT_EQ(missing_ok, 10);
  std::printf("lamp among interfering lights: max centre error %.3f px (8-bit, noise 3)\n",
              max_err);
}

}  // namespace
}  // namespace skywatch
