#include "engine/detection/point_targets.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

// Frame minus background estimate of pixel (x, y), the mean over channels.
double SignedStep(const Vibe& vibe, const cv::Mat& image, int x, int y) {
  const int channels = image.channels();
  const std::uint8_t* px = image.ptr<std::uint8_t>(y) + static_cast<std::size_t>(x) * channels;
  double sum = 0;
  for (int c = 0; c < channels; ++c) sum += px[c] - vibe.BackgroundMedian(x, y, c);
  return sum / channels;
}

// Frame minus previous frame at (x, y), the mean over channels.
double Change(const cv::Mat& image, const cv::Mat& previous, int x, int y) {
  const int channels = image.channels();
  const std::size_t at = static_cast<std::size_t>(x) * channels;
  const std::uint8_t* now = image.ptr<std::uint8_t>(y) + at;
  const std::uint8_t* before = previous.ptr<std::uint8_t>(y) + at;
  double sum = 0;
  for (int c = 0; c < channels; ++c) sum += now[c] - before[c];
  return sum / channels;
}

bool NearFiltered(const cv::Mat& filtered, int x, int y, int r) {
  const int x0 = std::max(0, x - r), x1 = std::min(filtered.cols - 1, x + r);
  const int y0 = std::max(0, y - r), y1 = std::min(filtered.rows - 1, y + r);
  for (int yy = y0; yy <= y1; ++yy) {
    const std::uint8_t* f = filtered.ptr<std::uint8_t>(yy);
    for (int xx = x0; xx <= x1; ++xx)
      if (f[xx]) return true;
  }
  return false;
}

}  // namespace

void PointTargetOptions::Check() const {
  auto fail = [](const char* field, const char* what) {
    throw std::invalid_argument(std::string("PointTargetOptions.") + field + ": " + what);
  };
  if (!(min_sigma > 0) || !std::isfinite(min_sigma)) fail("min_sigma", "must be > 0");
  if (!(min_step >= 0) || !std::isfinite(min_step)) fail("min_step", "must be >= 0");
  if (isolation_px < 1) fail("isolation_px", "must be >= 1");
  if (!(novelty >= 0 && novelty <= 1)) fail("novelty", "must be in [0, 1]");
}

int RestorePointTargets(const Vibe& vibe, const cv::Mat& image, const cv::Mat& previous,
                        const cv::Mat& mask, const PointTargetOptions& options, cv::Mat* filtered,
                        std::vector<RowSpan>* filtered_spans) {
  if (previous.size() != image.size() || previous.type() != image.type()) return 0;
  const cv::Mat& raw = vibe.foreground();
  const std::vector<RowSpan>& spans = vibe.foreground_spans();
  std::vector<cv::Point> marks;
  int points = 0;
  for (int y = 0; y < raw.rows; ++y) {
    const RowSpan s = spans.empty() ? RowSpan{0, raw.cols} : spans[y];
    const std::uint8_t* r = raw.ptr<std::uint8_t>(y);
    const std::uint8_t* f = filtered->ptr<std::uint8_t>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = s.begin; x < s.end; ++x) {
      if (!r[x] || f[x] || (m && !m[x])) continue;
      // Cheapest tests first: most raw pixels of a textured sky fail one.
      const double change = Change(image, previous, x, y);
      if (std::abs(change) < options.novelty * options.min_step) continue;
      if (NearFiltered(*filtered, x, y, options.isolation_px)) continue;
      const double step = SignedStep(vibe, image, x, y);
      if (std::abs(step) < options.min_step || change * step <= 0 ||
          std::abs(change) < options.novelty * std::abs(step))
        continue;
      if (std::abs(step) < options.min_sigma * vibe.NoiseSigma(x, y)) continue;
      // The blur's spread: the neighbour that differs most in the same sense.
      cv::Point best(-1, -1);
      double best_step = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= raw.cols || yy >= raw.rows)
            continue;
          if (!mask.empty() && !mask.at<std::uint8_t>(yy, xx)) continue;
          const double n = SignedStep(vibe, image, xx, yy) * (step > 0 ? 1 : -1);
          if (n > best_step) {
            best_step = n;
            best = {xx, yy};
          }
        }
      }
      if (best.x < 0) continue;  // no neighbour differs in the same sense
      marks.emplace_back(x, y);
      marks.push_back(best);
      ++points;
    }
  }
  for (const cv::Point& p : marks) {
    filtered->at<std::uint8_t>(p.y, p.x) = 255;
    if (filtered_spans->empty()) continue;
    RowSpan& s = (*filtered_spans)[p.y];
    if (s.empty()) {
      s = {p.x, p.x + 1};
    } else {
      s.begin = std::min(s.begin, p.x);
      s.end = std::max(s.end, p.x + 1);
    }
  }
  return points;
}

}  // namespace skywatch
