#include "engine/detection/vibe.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/detection/vibe_rows.h"

namespace skywatch {
namespace {

using vibe_rows::ClearColumns;
using vibe_rows::kChunk;
using vibe_rows::SortColumns;
using vibe_rows::SortingNetwork;

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("VibeOptions.") + field + ": " + what);
}

// From sorted samples: the width of the shortest window of h of them (for
// h = n/2 the "shorth"). A minority of stale samples (a ghost's rim, a slow
// object's trail) moves neither it nor the median, where the standard
// deviation of all samples would grow with them.
float ShorthWidth(const std::uint8_t* sorted, int n, int h) {
  int width = 255;
  for (int i = 0; i + h - 1 < n; ++i) width = std::min(width, sorted[i + h - 1] - sorted[i]);
  return static_cast<float>(width);
}

// The xorshift64 stream of Initialize's neighbour offsets: each state gives
// 8 bytes, lowest first, each byte an offset ((byte * 3) >> 8) - 1 in
// {-1, 0, 1}; the stream runs on across rows and planes.
class NeighbourOffsets {
 public:
  explicit NeighbourOffsets(std::uint64_t state) : state_(state) {}
  // The next 2n offsets of the stream: dx[i], dy[i] for pixel i.
  void Draw(int n, std::int8_t* dx, std::int8_t* dy) {
    bytes_.resize(2 * static_cast<std::size_t>(n));
    std::uint8_t* out = bytes_.data();
    const std::size_t total = bytes_.size();
    std::size_t i = 0;
    while (i < total && left_ > 0) {
      out[i++] = static_cast<std::uint8_t>(bits_);
      bits_ >>= 8;
      --left_;
    }
    for (; i + 8 <= total; i += 8) {
      const std::uint64_t b = Next();
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
      std::memcpy(out + i, &b, 8);  // lowest byte first
#else
      for (int j = 0; j < 8; ++j) out[i + j] = static_cast<std::uint8_t>(b >> (8 * j));
#endif
    }
    if (i < total) {
      bits_ = Next();
      left_ = 8;
      while (i < total) {
        out[i++] = static_cast<std::uint8_t>(bits_);
        bits_ >>= 8;
        --left_;
      }
    }
    for (int p = 0; p < n; ++p) {
      dx[p] = static_cast<std::int8_t>(((out[2 * p] * 3) >> 8) - 1);
      dy[p] = static_cast<std::int8_t>(((out[2 * p + 1] * 3) >> 8) - 1);
    }
  }

 private:
  std::uint64_t Next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return state_;
  }
  std::uint64_t state_;
  std::uint64_t bits_ = 0;
  int left_ = 0;
  std::vector<std::uint8_t> bytes_;
};

// out[x] = rows[dy[x] + 1][clamp(x + dx[x], 0, w - 1)] for one-byte pixels:
// the 3x3 neighbour picked by Initialize's offsets, as byte selects the
// compiler vectorises (all nine candidates are loaded, then selected).
void PickNeighbours(const std::uint8_t* const rows[3], const std::int8_t* __restrict dx,
                    const std::int8_t* __restrict dy, int w, std::uint8_t* __restrict out) {
  auto scalar = [&](int x) { return rows[dy[x] + 1][std::clamp(x + dx[x], 0, w - 1)]; };
  out[0] = scalar(0);
  out[w - 1] = scalar(w - 1);
  const std::uint8_t* __restrict up = rows[0];
  const std::uint8_t* __restrict mid = rows[1];
  const std::uint8_t* __restrict down = rows[2];
  for (int x = 1; x < w - 1; ++x) {
    const std::int8_t ox = dx[x], oy = dy[x];
    const std::uint8_t u0 = up[x - 1], u1 = up[x], u2 = up[x + 1];
    const std::uint8_t m0 = mid[x - 1], m1 = mid[x], m2 = mid[x + 1];
    const std::uint8_t d0 = down[x - 1], d1 = down[x], d2 = down[x + 1];
    const std::uint8_t u = ox < 0 ? u0 : (ox > 0 ? u2 : u1);
    const std::uint8_t m = ox < 0 ? m0 : (ox > 0 ? m2 : m1);
    const std::uint8_t d = ox < 0 ? d0 : (ox > 0 ? d2 : d1);
    out[x] = oy < 0 ? u : (oy > 0 ? d : m);
  }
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
  Require(!adaptive_radius || (min_radius >= 1 && min_radius <= radius), "min_radius",
          "must be in [1, radius]");
  Require(radius_window > 0 && radius_window <= 1, "radius_window", "must be in (0, 1]");
  Require(radius_per_sigma > 0 && radius_per_sigma <= 100, "radius_per_sigma",
          "must be in (0, 100]");
  Require(bootstrap_window_px == 0 || (bootstrap_window_px >= 3 && bootstrap_window_px % 2 == 1),
          "bootstrap_window_px", "must be 0 (off) or an odd number >= 3");
  Require(bootstrap_frames >= 1 && bootstrap_frames <= 1000, "bootstrap_frames",
          "must be in [1, 1000]");
  Require(radius_refresh_frames >= 1 && radius_refresh_frames <= 1024, "radius_refresh_frames",
          "must be in [1, 1024]");
}

Vibe::Vibe(VibeOptions options) : options_(options) {
  options_.Check();
  network_ = SortingNetwork(options_.num_samples);
  window_ = std::clamp(static_cast<int>(std::lround(options_.radius_window * options_.num_samples)),
                       2, options_.num_samples);
  {
    // E[width of the shortest window of h of n samples] for unit Gaussian
    // noise, by simulation (fixed seed: every Vibe gets the same value).
    std::mt19937 g(12345);
    std::normal_distribution<double> unit(0.0, 1.0);
    const int n = options_.num_samples;
    double total = 0;
    constexpr int kDraws = 4000;
    std::vector<double> v(n);
    for (int d = 0; d < kDraws; ++d) {
      for (double& x : v) x = unit(g);
      std::sort(v.begin(), v.end());
      double best = 1e9;
      for (int i = 0; i + window_ - 1 < n; ++i) best = std::min(best, v[i + window_ - 1] - v[i]);
      total += best;
    }
    width_per_sigma_ = static_cast<float>(total / kDraws);
  }
  {
    // One channel: R as a function of the shorth byte s, with the operations
    // of RadiusFromSigma(NoiseSigma) (sigma = 0 + s / width, over 1 channel):
    // a monotone step function, kept as its steps.
    auto radius_of = [&](int s) {
      const float sigma = (0.0f + static_cast<float>(s) / width_per_sigma_) / 1.0f;
      return RadiusFromSigma(sigma);
    };
    radius_base_ = static_cast<std::uint8_t>(radius_of(0));
    for (int s = 1; s < 256; ++s) {
      const int step = radius_of(s) - radius_of(s - 1);
      if (step == 0) continue;
      radius_thresholds_.push_back(static_cast<std::uint8_t>(s));
      radius_increments_.push_back(static_cast<std::uint8_t>(step));
    }
  }
  row_draw_ = options_.seed ^ 0x9e3779b9u;
  if (row_draw_ == 0) row_draw_ = 1;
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
  stride_ = (width_ + kChunk - 1) / kChunk * kChunk;
  plane_size_ = static_cast<std::size_t>(width_) * height_;
  // Every sample is written below (the padding columns too): no need to
  // clear them first.
  samples_.resize(static_cast<std::size_t>(stride_) * height_ * options_.num_samples * channels_);
  fg_run_.assign(plane_size_, 0);
  run_rows_.assign(height_, 0);
  held_.clear();
  row_count_.assign(stride_, 0);
  row_dist_.assign(stride_, 0);
  row_chunks_.assign(stride_ / kChunk, 0);
  row_frame_.assign(static_cast<std::size_t>(stride_) * channels_, 0);
  boot_row_.assign(static_cast<std::size_t>(width_), 0);
  row_sigma_.assign(width_, 0);
  row_shorth_.assign(stride_, 0);
  sort_rows_.assign(static_cast<std::size_t>(width_) * options_.num_samples, 0);
  foreground_ = cv::Mat::zeros(height_, width_, CV_8UC1);
  spans_.assign(height_, RowSpan{});
  foreground_count_ = 0;
  // The samples come from the frame with its small objects replaced by the
  // neighbourhood median (Bootstrap), so neither the objects' own pixels nor
  // their neighbours (3x3 sampling) hold the objects' values.
  const cv::Mat source = Bootstrap(frame);
  // Random 3x3 neighbours from a xorshift generator, 8 bits an offset
  // ((byte * 3) >> 8 is in {0, 1, 2}): a re-initialisation on a global change
  // (and a camera's first frame) must take milliseconds, not the ~0.5 s of a
  // std distribution per draw. A row's offsets are drawn at once (x, then y
  // of each pixel, in the stream's order), then the samples are picked from
  // the three source rows by byte selects that the compiler vectorises.
  NeighbourOffsets offsets(0x9e3779b97f4a7c15ull ^ options_.seed);
  const int w = width_, h = height_, ch = channels_;
  row_dx_.resize(static_cast<std::size_t>(w));
  row_dy_.resize(static_cast<std::size_t>(w));
  // Rows with a bootstrapped pixel in their 3x3 neighbourhood.
  std::vector<std::uint8_t> boot_near(static_cast<std::size_t>(h), 0);
  if (!boot_mask_.empty()) {
    for (int y = 0; y < h; ++y) {
      if (cv::countNonZero(boot_mask_.row(y)) == 0) continue;
      for (int d = -1; d <= 1; ++d) boot_near[std::clamp(y + d, 0, h - 1)] = 1;
    }
  }
  for (int k = 0; k < options_.num_samples; ++k) {
    for (int y = 0; y < h; ++y) {
      for (int c = 0; c < ch; ++c) ClearColumns(SampleRow(y, k, c), w, stride_);  // padding
      if (k == 0) {
        // Sample 0 is the pixel itself so a clean first frame is a clean model.
        const std::uint8_t* src = source.ptr<std::uint8_t>(y);
        for (int c = 0; c < ch; ++c) {
          std::uint8_t* __restrict out = SampleRow(y, 0, c);
          for (int x = 0; x < w; ++x) out[x] = src[x * ch + c];
        }
        continue;
      }
      offsets.Draw(w, row_dx_.data(), row_dy_.data());
      const std::int8_t* __restrict dx = row_dx_.data();
      const std::int8_t* __restrict dy = row_dy_.data();
      const std::uint8_t* rows[3] = {source.ptr<std::uint8_t>(std::max(y - 1, 0)),
                                     source.ptr<std::uint8_t>(y),
                                     source.ptr<std::uint8_t>(std::min(y + 1, h - 1))};
      auto pick = [&](int x, int c) {
        const int sx = std::clamp(x + dx[x], 0, w - 1);
        return rows[dy[x] + 1][sx * ch + c];
      };
      if (ch == 1) {
        PickNeighbours(rows, dx, dy, w, SampleRow(y, k, 0));
      } else {
        for (int c = 0; c < ch; ++c) {
          std::uint8_t* __restrict out = SampleRow(y, k, c);
          for (int x = 0; x < w; ++x) out[x] = pick(x, c);
        }
      }
      if (!boot_near[y]) continue;
      // A pixel beside a bootstrapped one takes its own value for that
      // sample: neither the object's value nor the median of a texture.
      const std::uint8_t* boot_rows[3] = {boot_mask_.ptr<std::uint8_t>(std::max(y - 1, 0)),
                                          boot_mask_.ptr<std::uint8_t>(y),
                                          boot_mask_.ptr<std::uint8_t>(std::min(y + 1, h - 1))};
      std::uint8_t* __restrict boot_picked = row_count_.data();  // scratch
      PickNeighbours(boot_rows, dx, dy, w, boot_picked);
      const std::uint8_t* __restrict boot_here = boot_rows[1];
      const std::uint8_t* __restrict f = frame.ptr<std::uint8_t>(y);
      if (ch == 1) {
        std::uint8_t* __restrict out = SampleRow(y, k, 0);
        for (int x = 0; x < w; ++x) {
          // Masks are 0/1: own = 0xff where the picked neighbour is
          // bootstrapped and the pixel itself is not (a blend, vectorised).
          const std::uint8_t own =
              static_cast<std::uint8_t>(0 - (boot_picked[x] & (boot_here[x] ^ 1)));
          out[x] = static_cast<std::uint8_t>((f[x] & own) | (out[x] & ~own));
        }
      } else {
        for (int x = 0; x < w; ++x) {
          if (!boot_picked[x] || boot_here[x]) continue;
          for (int c = 0; c < ch; ++c) SampleRow(y, k, c)[x] = f[x * ch + c];
        }
      }
    }
  }
  initial_objects_ = boot_mask_;
  boot_mask_.release();
  radius_.assign(static_cast<std::size_t>(stride_) * height_,
                 static_cast<std::uint8_t>(options_.radius));
  refresh_row_ = 0;
  RefreshRadius(0, height_);
}

cv::Mat Vibe::Bootstrap(const cv::Mat& frame) {
  boot_pixels_.clear();
  boot_values_.clear();
  boot_frames_left_ = 0;
  bootstrapped_ = 0;
  if (options_.bootstrap_window_px == 0) return frame;
  cv::Mat smooth;
  cv::medianBlur(frame, smooth, options_.bootstrap_window_px);
  const int w = width_, h = height_;
  // The frame's noise: a robust sigma (1.4826 x median absolute deviation)
  // of the frame around the median, mean over channels.
  std::vector<std::uint16_t> dev(plane_size_);
  std::vector<long> histogram(256, 0);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* f = frame.ptr<std::uint8_t>(y);
    const std::uint8_t* b = smooth.ptr<std::uint8_t>(y);
    for (int x = 0; x < w * channels_; x += channels_) {
      int d = 0;
      for (int c = 0; c < channels_; ++c) d += std::abs(static_cast<int>(f[x + c]) - b[x + c]);
      dev[static_cast<std::size_t>(y) * w + x / channels_] = static_cast<std::uint16_t>(d);
      ++histogram[std::min(255, d / channels_)];
    }
  }
  long below = 0;
  int mad = 0;
  while (mad < 255 && 2 * (below + histogram[mad]) < static_cast<long>(plane_size_)) {
    below += histogram[mad++];
  }
  const int limit = channels_ * RadiusFromSigma(1.4826f * static_cast<float>(std::max(mad, 1)));
  cv::Mat source = frame.clone();
  boot_mask_ = cv::Mat::zeros(h, w, CV_8UC1);
  for (std::size_t p = 0; p < plane_size_; ++p) {
    if (dev[p] <= limit) continue;
    boot_pixels_.push_back(static_cast<std::uint32_t>(p));
    boot_mask_.data[p] = 1;
    const int x = static_cast<int>(p % w), y = static_cast<int>(p / w);
    const std::uint8_t* b = smooth.ptr<std::uint8_t>(y) + x * channels_;
    std::uint8_t* f = source.ptr<std::uint8_t>(y) + x * channels_;
    for (int c = 0; c < channels_; ++c) {
      boot_values_.push_back(f[c]);
      f[c] = b[c];
    }
  }
  boot_frames_left_ = options_.bootstrap_frames;
  bootstrapped_ = static_cast<long>(boot_pixels_.size());
  return source;
}

bool Vibe::BootstrappedUnchanged(const std::uint8_t* frame_row, std::size_t i, int x, int y) const {
  const std::uint8_t* f = frame_row + x * channels_;
  int d = 0;
  for (int c = 0; c < channels_; ++c) {
    d += std::abs(static_cast<int>(f[c]) - boot_values_[i * channels_ + c]);
  }
  return d <= channels_ * Radius(x, y);
}

const std::uint8_t* Vibe::BootstrapSegmentationRow(const cv::Mat& frame, int y,
                                                   const BootstrapPass& pass) {
  const int w = width_;
  const std::uint32_t row_end = static_cast<std::uint32_t>(y + 1) * static_cast<std::uint32_t>(w);
  const std::uint8_t* frame_row = frame.ptr<std::uint8_t>(y);
  std::size_t i = pass.next;
  if (i == boot_pixels_.size() || boot_pixels_[i] >= row_end) return frame_row;  // none here
  std::uint8_t* row = boot_row_.data();
  std::copy(frame_row, frame_row + w, row);
  const std::uint8_t* sample0 = SampleRow(y, 0, 0);
  for (; i < boot_pixels_.size() && boot_pixels_[i] < row_end; ++i) {
    const int x = static_cast<int>(boot_pixels_[i] - row_end + static_cast<std::uint32_t>(w));
    if (BootstrappedUnchanged(frame_row, i, x, y)) row[x] = sample0[x];
  }
  return row;
}

void Vibe::ApplyBootstrapRow(const cv::Mat& frame, int y, BootstrapPass* pass) {
  std::uint8_t* fg = foreground_.ptr<std::uint8_t>(0);
  const int w = width_, h = height_;
  const std::uint32_t row_end = static_cast<std::uint32_t>(y + 1) * static_cast<std::uint32_t>(w);
  const std::uint8_t* frame_row = frame.ptr<std::uint8_t>(y);
  std::size_t i = pass->next;
  for (; i < boot_pixels_.size() && boot_pixels_[i] < row_end; ++i) {
    const std::uint32_t p = boot_pixels_[i];
    const int x = static_cast<int>(p - row_end + static_cast<std::uint32_t>(w));
    const bool unchanged = BootstrappedUnchanged(frame_row, i, x, y);  // since the first frame
    if (fg[p] && unchanged) {
      fg[p] = 0;
      --foreground_count_;
    }
    // At the end, a pixel that has not changed (static texture, a parked
    // object), or that is foreground (a moving cloud edge), is re-initialised
    // from this frame like any pixel at Initialize: its median samples would
    // otherwise keep it foreground for good (partly updated, it can match two
    // samples now and lose them to noise later).
    if (!pass->last || !(unchanged || fg[p])) continue;
    for (int k = 0; k < options_.num_samples; ++k) {
      const int sx = k == 0 ? x : std::clamp(x + neighbour_dx_[pass->t], 0, w - 1);
      const int sy = k == 0 ? y : std::clamp(y + neighbour_dy_[pass->t], 0, h - 1);
      pass->t = (pass->t + 1) % kTableSize;
      const std::uint8_t* src = frame.ptr<std::uint8_t>(sy) + sx * channels_;
      for (int c = 0; c < channels_; ++c) SampleRow(y, k, c)[x] = src[c];
    }
  }
  pass->next = i;
}

int Vibe::RadiusFromSigma(float sigma) const {
  if (!options_.adaptive_radius) return options_.radius;
  const float r = std::ceil(static_cast<float>(options_.radius_per_sigma) * sigma);
  return static_cast<int>(
      std::clamp(r, static_cast<float>(options_.min_radius), static_cast<float>(options_.radius)));
}

// Per row: the samples of each channel are sorted column-wise by a sorting
// network of byte min/max passes (vectorised), the shorth is the minimum of
// (sorted[i + h - 1] - sorted[i]); then R = RadiusFromSigma(mean sigma over
// the channels).
void Vibe::RefreshRadius(int y0, int y1) {
  if (!options_.adaptive_radius) return;
  const int n = options_.num_samples;
  const int h = window_;
  const int w = width_;
  const float k = static_cast<float>(options_.radius_per_sigma);
  const float channels = static_cast<float>(channels_);
  const float lo = static_cast<float>(options_.min_radius);
  const float hi = static_cast<float>(options_.radius);
  float* __restrict total = row_sigma_.data();
  std::uint8_t* __restrict shorth = row_shorth_.data();
#ifdef SKYWATCH_REGISTER_KERNELS
  const bool in_registers = n == vibe_rows::kRegisterN && h == vibe_rows::kRegisterWindow;
#else
  const bool in_registers = false;
#endif
  for (int y = y0; y < y1; ++y) {
    std::uint8_t* __restrict r = radius_.data() + static_cast<std::size_t>(y) * stride_;
    if (channels_ > 1) std::fill(total, total + w, 0.0f);
    for (int c = 0; c < channels_; ++c) {
      if (in_registers) {
#ifdef SKYWATCH_REGISTER_KERNELS
        vibe_rows::RegisterShorth(SampleRow(y, 0, c), static_cast<std::size_t>(channels_) * stride_,
                                  stride_, shorth);
#endif
      } else {
        for (int s = 0; s < n; ++s) {
          std::copy(SampleRow(y, s, c), SampleRow(y, s, c) + w, sort_rows_.data() + s * w);
        }
        SortColumns(sort_rows_.data(), w, network_);
        vibe_rows::ColumnShorth(sort_rows_.data(), w, n, h, shorth);
      }
      if (channels_ == 1) break;
      for (int x = 0; x < w; ++x) total[x] += static_cast<float>(shorth[x]) / width_per_sigma_;
    }
    if (channels_ == 1) {
      // The table radius_steps_ holds RadiusFromSigma(shorth / width_per_sigma_).
      vibe_rows::RadiusFromShorth(shorth, w, radius_base_, radius_thresholds_.data(),
                                  radius_increments_.data(),
                                  static_cast<int>(radius_thresholds_.size()), r);
      continue;
    }
    for (int x = 0; x < w; ++x) {
      // The operations of RadiusFromSigma(NoiseSigma(x, y)), in its order.
      r[x] = static_cast<std::uint8_t>(std::clamp(std::ceil(k * (total[x] / channels)), lo, hi));
    }
  }
}

std::vector<std::uint8_t> Vibe::Samples(int x, int y, int c) const {
  std::vector<std::uint8_t> v(options_.num_samples);
  for (int k = 0; k < options_.num_samples; ++k) v[k] = SampleRow(y, k, c)[x];
  return v;
}

float Vibe::BackgroundMean(int x, int y, int c) const {
  int sum = 0;
  for (int k = 0; k < options_.num_samples; ++k) sum += SampleRow(y, k, c)[x];
  return static_cast<float>(sum) / static_cast<float>(options_.num_samples);
}

float Vibe::BackgroundMedian(int x, int y, int c) const {
  const int n = options_.num_samples;
  std::uint8_t v[64];
  for (int k = 0; k < n; ++k) v[k] = SampleRow(y, k, c)[x];
  std::nth_element(v, v + n / 2, v + n);
  if (n % 2) return v[n / 2];
  const std::uint8_t below = *std::max_element(v, v + n / 2);
  return 0.5f * (static_cast<float>(below) + static_cast<float>(v[n / 2]));
}

void Vibe::BackgroundMedians(int y, int x0, int x1, int c, float* out) const {
  const int n = options_.num_samples, used = x1 - x0;
  if (used <= 0) return;
#ifdef SKYWATCH_REGISTER_KERNELS
  if (n == vibe_rows::kRegisterN) {
    vibe_rows::RegisterMedians(SampleRow(y, 0, c) + x0,
                               static_cast<std::size_t>(channels_) * stride_, used, stride_ - x0,
                               out);
    return;
  }
#endif
  // Whole vectors (the columns past x1 are sorted too, and ignored).
  const int w = (used + kChunk - 1) / kChunk * kChunk;
  const int copied = std::min(w, stride_ - x0);
  std::vector<std::uint8_t> sorted(static_cast<std::size_t>(n) * w, 0);
  for (int k = 0; k < n; ++k) {
    const std::uint8_t* s = SampleRow(y, k, c) + x0;
    std::copy(s, s + copied, sorted.data() + static_cast<std::size_t>(k) * w);
  }
  SortColumns(sorted.data(), w, network_);
  const std::uint8_t* mid = sorted.data() + static_cast<std::size_t>(n / 2) * w;
  const std::uint8_t* below = mid - w;  // the n/2-th smallest (even n)
  for (int x = 0; x < used; ++x) {
    // The operations of BackgroundMedian.
    out[x] = n % 2 ? static_cast<float>(mid[x])
                   : 0.5f * (static_cast<float>(below[x]) + static_cast<float>(mid[x]));
  }
}

float Vibe::NoiseSigma(int x, int y) const {
  float sigma = 0;
  for (int c = 0; c < channels_; ++c) {
    std::vector<std::uint8_t> v = Samples(x, y, c);
    std::sort(v.begin(), v.end());
    sigma += ShorthWidth(v.data(), options_.num_samples, window_) / width_per_sigma_;
  }
  return sigma / static_cast<float>(channels_);
}

void Vibe::Absorb(const cv::Mat& frame, const cv::Rect& roi, const cv::Mat& which) {
  for (int y = 0; y < roi.height; ++y) {
    const std::uint8_t* f = frame.ptr<std::uint8_t>(roi.y + y) + roi.x * channels_;
    const std::uint8_t* m = which.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (!m[x]) continue;
      for (int k = 0; k < options_.num_samples; ++k) {
        for (int c = 0; c < channels_; ++c)
          SampleRow(roi.y + y, k, c)[roi.x + x] = f[x * channels_ + c];
      }
      fg_run_[static_cast<std::size_t>(roi.y + y) * width_ + roi.x + x] = 0;
    }
  }
}

void Vibe::HoldFromAbsorption(std::vector<cv::Rect> boxes) { held_ = std::move(boxes); }

void Vibe::Apply(const cv::Mat& frame, cv::Mat* foreground) {
  Apply(frame);
  foreground_.copyTo(*foreground);
}

void Vibe::Apply(const cv::Mat& frame) {
  if (frame.cols != width_ || frame.rows != height_ || frame.channels() != channels_ ||
      frame.depth() != CV_8U) {
    throw std::invalid_argument("Vibe::Apply: frame size/type differs from the model");
  }
  foreground_count_ = 0;
  if (channels_ == 3) cv::split(frame, split_);
  // This frame's rows of the radius refresh, [begin, end).
  const int rows = (height_ + options_.radius_refresh_frames - 1) / options_.radius_refresh_frames;
  const int begin = refresh_row_, end = std::min(height_, refresh_row_ + rows);
  BootstrapPass boot;
  if (boot_frames_left_ > 0) {
    boot.active = true;
    boot.last = --boot_frames_left_ == 0;
  }
  // Row y - 1's updates write rows y - 2 .. y, all classified (and, in a
  // bootstrap frame, corrected) already: the same result as classifying the
  // whole frame first, while row y's model is still in the cache. Row y - 2
  // is then final for this frame: its refresh reads the sample lines the
  // segmentation and the updates just brought into the cache (the same radii
  // as refreshing after the frame).
  for (int y = 0; y < height_; ++y) {
    SegmentRow(frame, y, boot.active ? &boot : nullptr);
    if (boot.active) ApplyBootstrapRow(frame, y, &boot);
    if (y > 0) UpdateRow(frame, y - 1);
    if (y - 2 >= begin && y - 2 < end) RefreshRadius(y - 2, y - 1);
  }
  UpdateRow(frame, height_ - 1);
  RefreshRadius(std::max(begin, height_ - 2), end);
  if (boot.last) {
    boot_pixels_.clear();
    boot_values_.clear();
  }
  refresh_row_ = end < height_ ? end : 0;
}

void Vibe::SegmentRow(const cv::Mat& frame, int y, const BootstrapPass* boot) {
  const int w = width_;
  // One channel: the frame's row, or in a bootstrap frame its stand-in.
  const std::uint8_t* mono = channels_ != 1    ? nullptr
                             : boot != nullptr ? BootstrapSegmentationRow(frame, y, *boot)
                                               : frame.ptr<std::uint8_t>(y);
  const vibe_rows::SegmentRowArgs args{
      options_.num_samples, channels_,        options_.min_matches, w, stride_,
      row_count_.data(),    row_dist_.data(), row_chunks_.data()};
#ifdef SKYWATCH_REGISTER_KERNELS
  if (channels_ == 1) {
    // The kernel reads the frame's own row (w pixels): no padded copy.
    spans_[y] = vibe_rows::SegmentMonoRow(
        options_.num_samples, options_.min_matches, w, stride_, mono, SampleRow(y, 0, 0),
        radius_.data() + static_cast<std::size_t>(y) * stride_, spans_[y],
        foreground_.ptr<std::uint8_t>(y), &foreground_count_);
    return;
  }
#endif
  const std::uint8_t* f[3] = {};
  for (int c = 0; c < channels_; ++c) {
    const std::uint8_t* src = channels_ == 1 ? mono : split_[c].ptr<std::uint8_t>(y);
    if (w == stride_) {
      f[c] = src;  // no padding to add
    } else {
      std::uint8_t* padded = row_frame_.data() + static_cast<std::size_t>(c) * stride_;
      std::copy(src, src + w, padded);
      f[c] = padded;
    }
  }
  spans_[y] = vibe_rows::SegmentRow(
      args, f, SampleRow(y, 0, 0), radius_.data() + static_cast<std::size_t>(y) * stride_,
      spans_[y], foreground_.ptr<std::uint8_t>(y), &foreground_count_);
}

void Vibe::UpdateRow(const cv::Mat& frame, int y) {
  const int w = width_, h = height_;
  const int absorb = options_.absorb_after_frames;
  const std::uint8_t* fg_row = foreground_.ptr<std::uint8_t>(y);
  std::uint8_t* __restrict run = fg_run_.data() + static_cast<std::size_t>(y) * w;
  // Consecutive-foreground counters, only on rows that hold foreground now
  // or a non-zero counter from before.
  if (absorb > 0 && (!spans_[y].empty() || run_rows_[y])) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t next = static_cast<std::uint8_t>(run[x] + (run[x] < 255 ? 1 : 0));
      run[x] = fg_row[x] ? next : 0;
    }
    run_rows_[y] = !spans_[y].empty();
  }
  // A held pixel (HoldFromAbsorption) is not absorbed: the held boxes are
  // few and only looked at for the rare pixels due for absorption.
  auto held = [&](int x) {
    const cv::Point p(x, y);
    return std::any_of(held_.begin(), held_.end(),
                       [&](const cv::Rect& r) { return r.contains(p); });
  };
  auto updatable = [&](int x) {
    return fg_row[x] == 0 || (absorb > 0 && run[x] >= absorb && !held(x));
  };
  const int c_count = channels_;
  const std::uint8_t* f = frame.ptr<std::uint8_t>(y);
  // Self update: positions along the row drawn with mean gap phi.
  int t = NextRowStart();
  for (int x = jump_[t] - 1; x < w; x += jump_[t]) {
    t = (t + 1) % kTableSize;
    if (!updatable(x)) continue;
    for (int c = 0; c < c_count; ++c) SampleRow(y, sample_idx_[t], c)[x] = f[x * c_count + c];
  }
  if (options_.propagate) {
    // Spatial propagation, an independent draw of positions.
    for (int x = jump_[t] - 1; x < w; x += jump_[t]) {
      t = (t + 1) % kTableSize;
      if (!updatable(x)) continue;
      const int nx = std::clamp(x + neighbour_dx_[t], 0, w - 1);
      const int ny = std::clamp(y + neighbour_dy_[t], 0, h - 1);
      for (int c = 0; c < c_count; ++c) SampleRow(ny, sample_idx_[t], c)[nx] = f[x * c_count + c];
    }
  }
}

int Vibe::NextRowStart() {
  // xorshift32. Carrying on from where the last row's draws ended instead
  // (as until 2026-12-25) is a deterministic walk over the table that falls
  // into a short cycle (57 frames at 1024x1024, 5 at 200x160): 2.5 % (73 %)
  // of the pixels were never updated, so a target that stopped was never
  // absorbed there and a slow change of the sky never learned
  // (docs/detection.md "Update draws").
  row_draw_ ^= row_draw_ << 13;
  row_draw_ ^= row_draw_ >> 17;
  row_draw_ ^= row_draw_ << 5;
  return static_cast<int>(row_draw_ % kTableSize);
}

}  // namespace skywatch
