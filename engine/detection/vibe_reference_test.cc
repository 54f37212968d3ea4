// Vibe against a reference written per pixel from the definitions in
// vibe.h (no layout, no chunks, no early exit): the same masks, counts,
// samples and radii, frame after frame, for several sizes (widths that are
// and are not multiples of the 64-column chunks), mono and colour, fixed and
// adaptive radius, with and without the start-up bootstrap, absorption,
// Absorb and re-initialisation. The model right after Initialize is taken
// from Vibe (its sampling is checked by the tests of vibe_test.cc); the
// radius refresh by Vibe's per-pixel RadiusFromSigma(NoiseSigma), once the
// samples are known to be the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "engine/detection/vibe.h"

namespace skywatch {
namespace {

// The model of the reference: per pixel and channel, N samples; per pixel
// the radius and the consecutive-foreground counter. Random draws from the
// same tables as Vibe (VibeOptions::seed through std::mt19937), in the same
// order: row by row, self updates then propagations.
class ReferenceVibe {
 public:
  explicit ReferenceVibe(const VibeOptions& o) : o_(o) {
    constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
    constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
    row_draw_ = o.seed ^ 0x9e3779b9u;
    if (row_draw_ == 0) row_draw_ = 1;
    std::mt19937 rng(o.seed);
    std::uniform_int_distribution<int> jump(1, std::max(1, 2 * o.subsampling - 1));
    std::uniform_int_distribution<int> sample(0, o.num_samples - 1);
    std::uniform_int_distribution<int> neighbour(0, 7);
    for (int i = 0; i < kTable; ++i) {
      jump_.push_back(o.subsampling == 1 ? 1 : jump(rng));
      sample_.push_back(sample(rng));
      const int n = neighbour(rng);
      dx_.push_back(kDx[n]);
      dy_.push_back(kDy[n]);
    }
  }

  // Starts from the model of `vibe` right after vibe.Initialize(frame) (its
  // samples and radii; the counters are 0, the bootstrapped pixels those of
  // initial_objects() with their values in `frame`).
  void Initialize(const Vibe& vibe, const cv::Mat& frame) {
    w_ = vibe.width();
    h_ = vibe.height();
    ch_ = vibe.channels();
    samples_.assign(static_cast<std::size_t>(w_) * h_ * ch_, {});
    radius_.assign(static_cast<std::size_t>(w_) * h_, 0);
    run_.assign(static_cast<std::size_t>(w_) * h_, 0);
    for (int y = 0; y < h_; ++y) {
      for (int x = 0; x < w_; ++x) {
        for (int c = 0; c < ch_; ++c) samples_[Index(x, y) * ch_ + c] = vibe.Samples(x, y, c);
        radius_[Index(x, y)] = vibe.Radius(x, y);
      }
    }
    refresh_row_ = 0;
    boot_.clear();
    boot_frames_left_ = o_.bootstrap_window_px > 0 ? o_.bootstrap_frames : 0;
    if (vibe.initial_objects().empty()) return;
    for (int y = 0; y < h_; ++y) {
      for (int x = 0; x < w_; ++x) {
        if (vibe.initial_objects().at<std::uint8_t>(y, x))
          boot_.push_back({x, y, Pixel(frame, x, y)});
      }
    }
  }

  // Classifies and updates; the radius of the refreshed rows comes from
  // `vibe` afterwards (Refresh), its definition being Vibe's per-pixel
  // RadiusFromSigma(NoiseSigma).
  cv::Mat Apply(const cv::Mat& frame) {
    cv::Mat fg(h_, w_, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < h_; ++y) {
      for (int x = 0; x < w_; ++x) {
        int matches = 0;
        for (int k = 0; k < o_.num_samples; ++k) {
          int d = 0;
          for (int c = 0; c < ch_; ++c) {
            d += std::abs(frame.ptr<std::uint8_t>(y)[x * ch_ + c] -
                          samples_[Index(x, y) * ch_ + c][k]);
          }
          matches += d <= ch_ * radius_[Index(x, y)];
        }
        fg.at<std::uint8_t>(y, x) = matches < o_.min_matches ? 255 : 0;
      }
    }
    if (boot_frames_left_ > 0) Bootstrap(frame, fg, --boot_frames_left_ == 0);
    for (std::size_t p = 0; p < run_.size(); ++p) {
      run_[p] = fg.data[p] ? std::min(run_[p] + 1, 255) : 0;
    }
    for (int y = 0; y < h_; ++y) {
      Draw(y, [&](int x, int sy, int sx, int k) {
        const std::size_t p = Index(x, y);
        if (fg.data[p] && !(o_.absorb_after_frames > 0 && run_[p] >= o_.absorb_after_frames))
          return;
        for (int c = 0; c < ch_; ++c) {
          samples_[Index(sx, sy) * ch_ + c][k] = frame.ptr<std::uint8_t>(y)[x * ch_ + c];
        }
      });
    }
    return fg;
  }

  // VibeOptions::bootstrap_window_px: a bootstrapped pixel that matches its
  // first-frame value is background; at the last bootstrap frame those and
  // the ones still foreground take samples from this frame's 3x3
  // neighbourhood (sample 0: the pixel), drawn from the table's start.
  void Bootstrap(const cv::Mat& frame, cv::Mat& fg, bool last) {
    int t = 0;
    for (const BootPixel& b : boot_) {
      const std::vector<int> now = Pixel(frame, b.x, b.y);
      int d = 0;
      for (int c = 0; c < ch_; ++c) d += std::abs(now[c] - b.first[c]);
      const bool unchanged = d <= ch_ * radius_[Index(b.x, b.y)];
      std::uint8_t& f = fg.at<std::uint8_t>(b.y, b.x);
      if (unchanged) f = 0;
      if (!last || !(unchanged || f)) continue;
      for (int k = 0; k < o_.num_samples; ++k) {
        const int sx = k == 0 ? b.x : std::clamp(b.x + dx_[t], 0, w_ - 1);
        const int sy = k == 0 ? b.y : std::clamp(b.y + dy_[t], 0, h_ - 1);
        t = (t + 1) % kTable;
        const std::vector<int> v = Pixel(frame, sx, sy);
        for (int c = 0; c < ch_; ++c)
          samples_[Index(b.x, b.y) * ch_ + c][k] = static_cast<std::uint8_t>(v[c]);
      }
    }
    if (last) boot_.clear();
  }

  void Refresh(const Vibe& vibe) {
    const int end = NextRefreshEnd();
    if (o_.adaptive_radius) {
      for (int y = refresh_row_; y < end; ++y) {
        for (int x = 0; x < w_; ++x) {
          radius_[Index(x, y)] = vibe.RadiusFromSigma(vibe.NoiseSigma(x, y));
        }
      }
    }
    refresh_row_ = end < h_ ? end : 0;
  }

  void Absorb(const cv::Mat& frame, const cv::Rect& roi, const cv::Mat& which) {
    for (int y = 0; y < roi.height; ++y) {
      for (int x = 0; x < roi.width; ++x) {
        if (!which.at<std::uint8_t>(y, x)) continue;
        const std::size_t p = Index(roi.x + x, roi.y + y);
        for (int c = 0; c < ch_; ++c) {
          const std::uint8_t v = frame.ptr<std::uint8_t>(roi.y + y)[(roi.x + x) * ch_ + c];
          std::fill(samples_[p * ch_ + c].begin(), samples_[p * ch_ + c].end(), v);
        }
        run_[p] = 0;
      }
    }
  }

  const std::vector<std::uint8_t>& Samples(int x, int y, int c) const {
    return samples_[Index(x, y) * ch_ + c];
  }
  int Radius(int x, int y) const { return radius_[Index(x, y)]; }

 private:
  static constexpr int kTable = 4096;
  struct BootPixel {
    int x, y;
    std::vector<int> first;  // its value in the first frame, per channel
  };
  std::vector<int> Pixel(const cv::Mat& frame, int x, int y) const {
    std::vector<int> v(static_cast<std::size_t>(ch_));
    for (int c = 0; c < ch_; ++c) v[c] = frame.ptr<std::uint8_t>(y)[x * ch_ + c];
    return v;
  }
  std::size_t Index(int x, int y) const { return static_cast<std::size_t>(y) * w_ + x; }
  int NextRefreshEnd() const {
    const int rows = (h_ + o_.radius_refresh_frames - 1) / o_.radius_refresh_frames;
    return std::min(h_, refresh_row_ + rows);
  }
  // The draws of row y: to(x, sample row, sample column, k).
  template <typename To>
  void Draw(int y, To&& to) {
    row_draw_ ^= row_draw_ << 13;
    row_draw_ ^= row_draw_ >> 17;
    row_draw_ ^= row_draw_ << 5;
    int t = static_cast<int>(row_draw_ % kTable);
    for (int x = jump_[t] - 1; x < w_; x += jump_[t]) {
      t = (t + 1) % kTable;
      to(x, y, x, sample_[t]);
    }
    if (o_.propagate) {
      for (int x = jump_[t] - 1; x < w_; x += jump_[t]) {
        t = (t + 1) % kTable;
        to(x, std::clamp(y + dy_[t], 0, h_ - 1), std::clamp(x + dx_[t], 0, w_ - 1), sample_[t]);
      }
    }
  }

  VibeOptions o_;
  int w_ = 0, h_ = 0, ch_ = 0, refresh_row_ = 0, boot_frames_left_ = 0;
  std::uint32_t row_draw_ = 0;  // each row's start in the tables (VibeOptions::seed)
  std::vector<BootPixel> boot_;
  std::vector<int> jump_, sample_, dx_, dy_;
  std::vector<std::vector<std::uint8_t>> samples_;  // [pixel * channels + c][k]
  std::vector<int> radius_, run_;
};

struct Case {
  int w, h, channels;
  bool adaptive;
  int bootstrap_window_px;
  int num_samples, min_matches, absorb_after_frames;
};

// A textured, noisy scene (some columns much noisier), a moving dark disc,
// a static bright square, a global step at frame `step`.
cv::Mat Scene(const Case& c, int i, int step, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 3.0);
  cv::Mat m(c.h, c.w, CV_8UC(c.channels));
  for (int y = 0; y < c.h; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < c.w * c.channels; ++x) {
      const double v = 100 + 30 * std::sin(x * 0.03 + y * 0.02) + (i >= step ? 60 : 0) +
                       noise(rng) * ((x / c.channels) % 97 < 10 ? 4 : 1);
      row[x] = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  cv::circle(m, cv::Point((5 + 3 * i) % c.w, (7 + 2 * i) % c.h), 3, cv::Scalar::all(10 + i),
             cv::FILLED);
  cv::rectangle(m, cv::Rect(c.w / 3, c.h / 3, 4, 4), cv::Scalar::all(250), cv::FILLED);
  return m;
}

void Compare(const Case& c) {
  SCOPED_TRACE(testing::Message() << c.w << "x" << c.h << " channels " << c.channels << " adaptive "
                                  << c.adaptive << " bootstrap " << c.bootstrap_window_px << " N "
                                  << c.num_samples << " #min " << c.min_matches << " absorb "
                                  << c.absorb_after_frames);
  VibeOptions o;
  o.adaptive_radius = c.adaptive;
  o.bootstrap_window_px = c.bootstrap_window_px;
  o.bootstrap_frames = 4;
  o.num_samples = c.num_samples;
  o.min_matches = c.min_matches;
  o.absorb_after_frames = c.absorb_after_frames;
  o.radius_refresh_frames = 3;
  Vibe vibe(o);
  ReferenceVibe ref(o);
  std::mt19937 rng(static_cast<unsigned>(c.w * 31 + c.h));
  constexpr int kFrames = 24, kStep = 12;
  int compared = 0;
  long foreground = 0;
  auto initialize = [&](const cv::Mat& frame) {
    vibe.Initialize(frame);
    ref.Initialize(vibe, frame);
  };
  initialize(Scene(c, 0, kStep, rng));
  for (int i = 1; i < kFrames; ++i) {
    const cv::Mat frame = Scene(c, i, kStep, rng);
    if (i == kStep) {  // the detector's re-initialisation on a global change
      initialize(frame);
      continue;
    }
    vibe.Apply(frame);
    const cv::Mat expected = ref.Apply(frame);
    ASSERT_EQ(cv::countNonZero(expected != vibe.foreground()), 0) << "mask, frame " << i;
    ASSERT_EQ(vibe.foreground_count(), cv::countNonZero(expected)) << "frame " << i;
    foreground += vibe.foreground_count();
    for (int y = 0; y < c.h; ++y) {
      const RowSpan s = vibe.foreground_spans()[y];
      for (int x = 0; x < c.w; ++x) {
        if (expected.at<std::uint8_t>(y, x)) {
          ASSERT_TRUE(x >= s.begin && x < s.end) << x << "," << y;
        }
        for (int ch = 0; ch < c.channels; ++ch) {
          ASSERT_EQ(vibe.Samples(x, y, ch), ref.Samples(x, y, ch))
              << x << "," << y << " frame " << i;
        }
      }
    }
    ref.Refresh(vibe);
    std::vector<float> medians(static_cast<std::size_t>(c.w));
    for (int y = 0; y < c.h; ++y) {
      for (int ch = 0; ch < c.channels; ++ch) {
        vibe.BackgroundMedians(y, 0, c.w, ch, medians.data());
        for (int x = 0; x < c.w; ++x) {
          ASSERT_EQ(medians[x], vibe.BackgroundMedian(x, y, ch)) << x << "," << y;
        }
        // A region's columns (the detector's use): any start, up to the end.
        const int x0 = (y * 37 + i) % c.w;
        vibe.BackgroundMedians(y, x0, c.w, ch, medians.data());
        for (int x = x0; x < c.w; ++x) {
          ASSERT_EQ(medians[x - x0], vibe.BackgroundMedian(x, y, ch)) << x << "," << y;
        }
      }
      for (int x = 0; x < c.w; ++x) ASSERT_EQ(vibe.Radius(x, y), ref.Radius(x, y)) << x << "," << y;
    }
    if (i % 5 == 0) {  // the detector's absorption of a ghost
      const cv::Rect roi(0, 0, (c.w + 1) / 2, (c.h + 1) / 2);
      const cv::Mat which = vibe.foreground()(roi).clone();
      vibe.Absorb(frame, roi, which);
      ref.Absorb(frame, roi, which);
    }
    ++compared;
  }
  EXPECT_EQ(compared, kFrames - 2);
  EXPECT_GT(foreground, 0);  // the comparison covered foreground pixels
}

TEST(VibeReference, SameMasksSamplesAndRadiiAsThePerPixelDefinition) {
  for (const int channels : {1, 3}) {
    for (const bool adaptive : {false, true}) {
      Compare({160, 40, channels, adaptive, 0, 20, 2, 3});
      Compare({160, 40, channels, adaptive, 15, 20, 2, 3});
      Compare({128, 20, channels, adaptive, 15, 20, 2, 90});  // whole chunks
      Compare({67, 33, channels, adaptive, 0, 7, 3, 0});
      Compare({1, 5, channels, adaptive, 0, 20, 1, 3});
      Compare({130, 12, channels, adaptive, 0, 64, 5, 4});
    }
  }
}

}  // namespace
}  // namespace skywatch
