#include "engine/detection/vibe.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <random>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("VibeOptions.") + field + ": " + what);
}

}  // namespace

void VibeOptions::Check() const {
  Require(num_samples >= 1 && num_samples <= 64, "num_samples", "must be in [1, 64]");
  Require(radius >= 1 && radius <= 255, "radius", "must be in [1, 255]");
  Require(min_matches >= 1 && min_matches <= num_samples, "min_matches",
          "must be in [1, num_samples]");
  Require(subsampling >= 1 && subsampling <= 256, "subsampling", "must be in [1, 256]");
  Require(absorb_after_frames >= 0 && absorb_after_frames <= 255, "absorb_after_frames",
          "must be in [0, 255]");
}

Vibe::Vibe(VibeOptions options) : options_(options) {
  options_.Check();
  std::mt19937 rng(options_.seed);
  const int phi = options_.subsampling;
  std::uniform_int_distribution<int> jump(1, std::max(1, 2 * phi - 1));
  std::uniform_int_distribution<int> sample(0, options_.num_samples - 1);
  std::uniform_int_distribution<int> neighbour(0, 7);
  static constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
  static constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  jump_.resize(kTableSize);
  sample_idx_.resize(kTableSize);
  neighbour_dx_.resize(kTableSize);
  neighbour_dy_.resize(kTableSize);
  for (int i = 0; i < kTableSize; ++i) {
    jump_[i] = static_cast<std::uint16_t>(phi == 1 ? 1 : jump(rng));
    sample_idx_[i] = static_cast<std::uint8_t>(sample(rng));
    const int n = neighbour(rng);
    neighbour_dx_[i] = static_cast<std::int8_t>(kDx[n]);
    neighbour_dy_[i] = static_cast<std::int8_t>(kDy[n]);
  }
}

void Vibe::Initialize(const cv::Mat& frame) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3)) {
    throw std::invalid_argument("Vibe::Initialize: expected a non-empty CV_8UC1 or CV_8UC3 frame");
  }
  width_ = frame.cols;
  height_ = frame.rows;
  channels_ = frame.channels();
  plane_size_ = static_cast<std::size_t>(width_) * height_;
  samples_.assign(plane_size_ * options_.num_samples * channels_, 0);
  fg_run_.assign(plane_size_, 0);
  row_count_.assign(width_, 0);
  row_dist_.assign(width_, 0);
  std::mt19937 rng(options_.seed ^ 0x9e3779b9u);
  std::uniform_int_distribution<int> offset(-1, 1);
  for (int k = 0; k < options_.num_samples; ++k) {
    for (int y = 0; y < height_; ++y) {
      const int row = y * width_;
      for (int x = 0; x < width_; ++x) {
        // Sample 0 is the pixel itself so a clean first frame is a clean model.
        const int sx = k == 0 ? x : std::clamp(x + offset(rng), 0, width_ - 1);
        const int sy = k == 0 ? y : std::clamp(y + offset(rng), 0, height_ - 1);
        const std::uint8_t* src = frame.ptr<std::uint8_t>(sy) + sx * channels_;
        for (int c = 0; c < channels_; ++c) Plane(k, c)[row + x] = src[c];
      }
    }
  }
}

float Vibe::BackgroundMean(int x, int y, int c) const {
  const std::size_t p = static_cast<std::size_t>(y) * width_ + x;
  int sum = 0;
  for (int k = 0; k < options_.num_samples; ++k) sum += Plane(k, c)[p];
  return static_cast<float>(sum) / static_cast<float>(options_.num_samples);
}

void Vibe::Absorb(const cv::Mat& frame, const cv::Rect& roi, const cv::Mat& which) {
  for (int y = 0; y < roi.height; ++y) {
    const std::uint8_t* f = frame.ptr<std::uint8_t>(roi.y + y) + roi.x * channels_;
    const std::uint8_t* m = which.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (!m[x]) continue;
      const std::size_t p = static_cast<std::size_t>(roi.y + y) * width_ + roi.x + x;
      for (int k = 0; k < options_.num_samples; ++k) {
        for (int c = 0; c < channels_; ++c) Plane(k, c)[p] = f[x * channels_ + c];
      }
      fg_run_[p] = 0;
    }
  }
}

void Vibe::Apply(const cv::Mat& frame, cv::Mat* foreground) {
  if (frame.cols != width_ || frame.rows != height_ || frame.channels() != channels_ ||
      frame.depth() != CV_8U) {
    throw std::invalid_argument("Vibe::Apply: frame size/type differs from the model");
  }
  Segment(frame, foreground);
  Update(frame, *foreground);
}

void Vibe::Segment(const cv::Mat& frame, cv::Mat* foreground) {
  foreground->create(height_, width_, CV_8UC1);
  const int n = options_.num_samples;
  const std::uint8_t min_matches = static_cast<std::uint8_t>(options_.min_matches);
  const int w = width_;
  std::uint8_t* __restrict count = row_count_.data();
  if (channels_ == 3) cv::split(frame, split_);
  const std::uint8_t radius = static_cast<std::uint8_t>(options_.radius);
  const std::uint16_t radius3 = static_cast<std::uint16_t>(3 * options_.radius);
  for (int y = 0; y < height_; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    std::fill(count, count + w, std::uint8_t{0});
    for (int k = 0; k < n; ++k) {
      if (channels_ == 1) {
        const std::uint8_t* __restrict f = frame.ptr<std::uint8_t>(y);
        const std::uint8_t* __restrict s = Plane(k, 0) + row;
        for (int x = 0; x < w; ++x) {
          const std::uint8_t d =
              static_cast<std::uint8_t>(std::max(f[x], s[x]) - std::min(f[x], s[x]));
          count[x] = static_cast<std::uint8_t>(count[x] + (d <= radius ? 1 : 0));
        }
      } else {
        std::uint16_t* __restrict dist = row_dist_.data();
        std::fill(dist, dist + w, std::uint16_t{0});
        for (int c = 0; c < 3; ++c) {
          const std::uint8_t* __restrict f = split_[c].ptr<std::uint8_t>(y);
          const std::uint8_t* __restrict s = Plane(k, c) + row;
          for (int x = 0; x < w; ++x) {
            dist[x] =
                static_cast<std::uint16_t>(dist[x] + std::max(f[x], s[x]) - std::min(f[x], s[x]));
          }
        }
        for (int x = 0; x < w; ++x) {
          count[x] = static_cast<std::uint8_t>(count[x] + (dist[x] <= radius3 ? 1 : 0));
        }
      }
      // Early exit for the row once every pixel has #min matches (typical of
      // sky rows after two or three planes). Checked every few planes so the
      // check costs less than it saves.
      if (k + 1 >= options_.min_matches && ((k + 1 - options_.min_matches) % 3 == 0)) {
        std::uint8_t lowest = 255;
        for (int x = 0; x < w; ++x) lowest = std::min(lowest, count[x]);
        if (lowest >= min_matches) break;
      }
    }
    std::uint8_t* __restrict out = foreground->ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) out[x] = count[x] < min_matches ? 255 : 0;
  }
}

void Vibe::Update(const cv::Mat& frame, const cv::Mat& foreground) {
  const int w = width_, h = height_;
  const int absorb = options_.absorb_after_frames;
  // Consecutive-foreground counters (vectorised pass).
  if (absorb > 0) {
    std::uint8_t* __restrict run = fg_run_.data();
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* __restrict fg = foreground.ptr<std::uint8_t>(y);
      std::uint8_t* __restrict r = run + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const std::uint8_t next = static_cast<std::uint8_t>(r[x] + (r[x] < 255 ? 1 : 0));
        r[x] = fg[x] ? next : 0;
      }
    }
  }
  auto updatable = [&](int x, int y, const std::uint8_t* fg_row) {
    return fg_row[x] == 0 || (absorb > 0 && fg_run_[static_cast<std::size_t>(y) * w + x] >= absorb);
  };
  const int c_count = channels_;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* fg_row = foreground.ptr<std::uint8_t>(y);
    const std::uint8_t* f = frame.ptr<std::uint8_t>(y);
    // Self update: positions along the row drawn with mean gap phi.
    int t = table_pos_;
    for (int x = jump_[t] - 1; x < w; x += jump_[t]) {
      t = (t + 1) % kTableSize;
      if (!updatable(x, y, fg_row)) continue;
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      for (int c = 0; c < c_count; ++c) Plane(sample_idx_[t], c)[p] = f[x * c_count + c];
    }
    if (options_.propagate) {
      // Spatial propagation, an independent draw of positions.
      for (int x = jump_[t] - 1; x < w; x += jump_[t]) {
        t = (t + 1) % kTableSize;
        if (!updatable(x, y, fg_row)) continue;
        const int nx = std::clamp(x + neighbour_dx_[t], 0, w - 1);
        const int ny = std::clamp(y + neighbour_dy_[t], 0, h - 1);
        const std::size_t q = static_cast<std::size_t>(ny) * w + nx;
        for (int c = 0; c < c_count; ++c) Plane(sample_idx_[t], c)[q] = f[x * c_count + c];
      }
    }
    table_pos_ = (t + 17) % kTableSize;
  }
}

}  // namespace skywatch
