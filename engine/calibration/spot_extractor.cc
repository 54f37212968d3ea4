#include "engine/calibration/spot_extractor.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace skywatch {

void SpotCentreOptions::Check() const {
  if (levels.empty()) throw std::invalid_argument("SpotCentreOptions.levels must not be empty");
  for (double l : levels) {
    if (!(l > 0 && l < 1))
      throw std::invalid_argument("SpotCentreOptions.levels must be in (0, 1)");
  }
}

void SpotExtractorOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("SpotExtractorOptions." + what);
  };
  if (!(min_threshold > 0)) fail("min_threshold must be positive");
  if (!(k_sigma >= 0)) fail("k_sigma must be >= 0");
  if (!(min_peak > 0)) fail("min_peak must be positive");
  if (min_area_px < 1 || max_area_px < min_area_px) fail("need 1 <= min_area_px <= max_area_px");
  if (!(max_axis_ratio >= 1)) fail("max_axis_ratio must be >= 1");
  if (!(min_fill >= 0 && min_fill <= 1)) fail("min_fill must be in [0, 1]");
  if (roi_margin_px < 1) fail("roi_margin_px must be >= 1");
  if (!(max_jump_px > 0)) fail("max_jump_px must be positive");
  if (!(static_radius_px > 0)) fail("static_radius_px must be positive");
  if (static_frames < 2) fail("static_frames must be >= 2");
  centre.Check();
}

namespace {

struct ConicFit {
  Eigen::Vector2d centre;
  double major = 0, minor = 0;
};

// Least-squares conic a x^2 + b xy + c y^2 + d x + e y + f = 0 normalised
// by a + c = 1 (invariant under rotation, never 0 for an ellipse), so it is a
// linear 5-unknown problem: with c = 1 - a,
//   a (x^2 - y^2) + b xy + d x + e y + f = -y^2.
// `normal` and `rhs` are the accumulated normal equations.
std::optional<ConicFit> FitEllipse(const Eigen::Matrix<double, 5, 5>& normal,
                                   const Eigen::Matrix<double, 5, 1>& rhs) {
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(normal);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 5, 1> p = ldlt.solve(rhs);
  if (!p.allFinite()) return std::nullopt;
  const double a = p[0], b = p[1], c = 1 - p[0], d = p[2], e = p[3], f = p[4];
  const double det = 4 * a * c - b * b;
  if (!(det > 0)) return std::nullopt;
  ConicFit fit;
  fit.centre = Eigen::Vector2d((b * e - 2 * c * d) / det, (b * d - 2 * a * e) / det);
  // Semi-axes from the centred conic: [x y] M [x y]^T = -f', f' = f + (d x0 + e y0) / 2.
  const double fc = f + 0.5 * (d * fit.centre.x() + e * fit.centre.y());
  Eigen::Matrix2d M;
  M << a, b / 2, b / 2, c;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> m(M);
  const double l0 = m.eigenvalues()(0), l1 = m.eigenvalues()(1);
  if (l0 * fc < 0 && l1 * fc < 0) {
    fit.major = std::sqrt(-fc / l0);
    fit.minor = std::sqrt(-fc / l1);
    if (fit.major < fit.minor) std::swap(fit.major, fit.minor);
  }
  return fit;
}

}  // namespace

std::optional<SpotCentre> LocateSpotCentre(const cv::Mat& image, const cv::Rect& roi_in,
                                           const SpotCentreOptions& options) {
  const cv::Rect roi = roi_in & cv::Rect(0, 0, image.cols, image.rows);
  if (roi.width < 3 || roi.height < 3 || image.channels() != 1) return std::nullopt;
  const int W = roi.width, H = roi.height;
  // The ROI as floats (small: copying is cheap and keeps one code path).
  float buf_stack[64 * 64];
  std::vector<float> buf_heap;
  float* v = buf_stack;
  if (W * H > 64 * 64) {
    buf_heap.resize(static_cast<std::size_t>(W) * H);
    v = buf_heap.data();
  }
  for (int y = 0; y < H; ++y) {
    const int yy = roi.y + y;
    switch (image.depth()) {
      case CV_8U: {
        const std::uint8_t* row = image.ptr<std::uint8_t>(yy) + roi.x;
        for (int x = 0; x < W; ++x) v[y * W + x] = row[x];
        break;
      }
      case CV_16U: {
        const std::uint16_t* row = image.ptr<std::uint16_t>(yy) + roi.x;
        for (int x = 0; x < W; ++x) v[y * W + x] = row[x];
        break;
      }
      case CV_32F: {
        const float* row = image.ptr<float>(yy) + roi.x;
        for (int x = 0; x < W; ++x) v[y * W + x] = row[x];
        break;
      }
      default:
        return std::nullopt;
    }
  }
  // Background: median of the ROI's border; peak: its brightest pixel.
  float border[4 * 128];
  int nb = 0;
  for (int x = 0; x < W && nb < 4 * 128 - 2; ++x) {
    border[nb++] = v[x];
    border[nb++] = v[(H - 1) * W + x];
  }
  for (int y = 1; y < H - 1 && nb < 4 * 128 - 2; ++y) {
    border[nb++] = v[y * W];
    border[nb++] = v[y * W + W - 1];
  }
  std::nth_element(border, border + nb / 2, border + nb);
  const double background = border[nb / 2];
  int peak_i = 0;
  for (int i = 1; i < W * H; ++i)
    if (v[i] > v[peak_i]) peak_i = i;
  const double peak = v[peak_i] - background;
  if (!(peak > 0)) return std::nullopt;

  // Conditioning: coordinates relative to the peak pixel, scaled.
  const double ox = peak_i % W, oy = peak_i / W;
  const double s = 2.0 / std::max(W, H);
  // Region membership by stamp (mask[i] == stamp: in this level's region),
  // so no clearing per level; every scan is limited to the region's box.
  thread_local std::vector<std::uint32_t> mask;
  thread_local std::uint32_t stamp = 0;
  thread_local std::vector<int> stack;
  if (mask.size() < static_cast<std::size_t>(W) * H) {
    mask.assign(static_cast<std::size_t>(W) * H, 0);
    stamp = 0;
  }
  stack.reserve(2 * static_cast<std::size_t>(W) * H);
  const int peak_x = peak_i % W, peak_y = peak_i / W;
  std::vector<Eigen::Vector2d> centres;
  centres.reserve(options.levels.size());
  SpotCentre out;
  out.peak = peak;
  out.background = background;
  const std::size_t middle = options.levels.size() / 2;
  for (std::size_t li = 0; li < options.levels.size(); ++li) {
    const float L = static_cast<float>(background + options.levels[li] * peak);
    if (++stamp == 0) {  // wrapped: start again from a clean mask
      std::fill(mask.begin(), mask.end(), 0);
      stamp = 1;
    }
    // Region above L connected to the peak (4-connectivity).
    // The stack holds (x, y) pairs: no integer division per pixel.
    stack.clear();
    stack.push_back(peak_x);
    stack.push_back(peak_y);
    mask[peak_i] = stamp;
    bool touches_border = false;
    int x0 = W, x1 = -1, y0 = H, y1 = -1;
    while (!stack.empty()) {
      const int y = stack.back();
      stack.pop_back();
      const int x = stack.back();
      stack.pop_back();
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
      if (x == 0 || y == 0 || x == W - 1 || y == H - 1) {
        touches_border = true;
        break;
      }
      const int i = y * W + x;
      const int nbr[4] = {i - 1, i + 1, i - W, i + W};
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k) {
        const int n = nbr[k];
        if (mask[n] != stamp && v[n] >= L) {
          mask[n] = stamp;
          stack.push_back(nx[k]);
          stack.push_back(ny[k]);
        }
      }
    }
    if (touches_border) continue;  // the ROI cuts this contour
    // Sub-pixel crossings on the edges leaving the region; the normal
    // equations of the conic fit accumulated as plain sums (design vector
    // m = (x^2 - y^2, xy, x, y, 1), rhs = -y^2 m).
    double acc[20] = {};
    int n_points = 0;
    auto add = [&](double x, double y) {
      x = (x - ox) * s;
      y = (y - oy) * s;
      const double m[5] = {x * x - y * y, x * y, x, y, 1.0};
      const double yy = y * y;
      int k = 0;
      for (int r = 0; r < 5; ++r)
        for (int c = r; c < 5; ++c) acc[k++] += m[r] * m[c];
      for (int r = 0; r < 5; ++r) acc[15 + r] -= yy * m[r];
      ++n_points;
    };
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const int i = y * W + x;
        if (mask[i] != stamp) continue;
        const float vi = v[i];
        const int nbr[4] = {i - 1, i + 1, i - W, i + W};
        const int dx[4] = {-1, 1, 0, 0};
        const int dy[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          const int n = nbr[k];
          if (mask[n] == stamp) continue;
          const float vn = v[n];
          const double frac = vi > vn ? (vi - L) / (vi - vn) : 0.5;
          add(x + dx[k] * frac, y + dy[k] * frac);
        }
      }
    }
    Eigen::Matrix<double, 5, 5> N;
    Eigen::Matrix<double, 5, 1> rhs;
    for (int r = 0, k = 0; r < 5; ++r) {
      for (int c = r; c < 5; ++c, ++k) N(r, c) = N(c, r) = acc[k];
      rhs[r] = acc[15 + r];
    }
    if (n_points < 6) continue;
    const auto fit = FitEllipse(N, rhs);
    if (!fit) continue;
    const Eigen::Vector2d c(fit->centre.x() / s + ox + roi.x, fit->centre.y() / s + oy + roi.y);
    centres.push_back(c);
    if (li == middle || out.major_px == 0) {
      out.major_px = fit->major / s;
      out.minor_px = fit->minor / s;
    }
  }
  if (centres.empty()) return std::nullopt;
  out.num_levels = static_cast<int>(centres.size());
  if (options.combine == CentreCombine::kMean) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const auto& c : centres) sum += c;
    out.centre = sum / centres.size();
  } else {
    std::vector<double> xs, ys;
    for (const auto& c : centres) {
      xs.push_back(c.x());
      ys.push_back(c.y());
    }
    auto median = [](std::vector<double>& a) {
      std::sort(a.begin(), a.end());
      const std::size_t n = a.size();
      return n % 2 ? a[n / 2] : 0.5 * (a[n / 2 - 1] + a[n / 2]);
    };
    out.centre = Eigen::Vector2d(median(xs), median(ys));
  }
  return out;
}

SpotExtractor::SpotExtractor(const SpotExtractorOptions& options) : options_(options) {
  options_.Check();
}

std::optional<LampSpot> SpotExtractor::Process(const cv::Mat& frame_in) {
  cv::Mat frame = frame_in;
  if (frame.channels() == 3) cv::cvtColor(frame_in, frame, cv::COLOR_BGR2GRAY);
  if (frame.channels() == 4) cv::cvtColor(frame_in, frame, cv::COLOR_BGRA2GRAY);
  if (frame.depth() != CV_8U && frame.depth() != CV_16U && frame.depth() != CV_32F)
    frame.convertTo(frame, CV_32F);
  candidates_.clear();

  // Robust background and noise from a subsample (median, MAD).
  std::vector<float> sample;
  sample.reserve((frame.rows / 8 + 1) * (frame.cols / 8 + 1));
  cv::Mat f32;
  frame.convertTo(f32, CV_32F);
  for (int y = 0; y < f32.rows; y += 8) {
    const float* row = f32.ptr<float>(y);
    for (int x = 0; x < f32.cols; x += 8) sample.push_back(row[x]);
  }
  std::nth_element(sample.begin(), sample.begin() + sample.size() / 2, sample.end());
  const double med = sample[sample.size() / 2];
  for (float& s : sample) s = std::abs(s - static_cast<float>(med));
  std::nth_element(sample.begin(), sample.begin() + sample.size() / 2, sample.end());
  const double noise = 1.4826 * sample[sample.size() / 2];
  const double thr = std::max(options_.min_threshold, med + options_.k_sigma * noise);

  cv::Mat binary, labels, stats, centroids;
  cv::threshold(f32, binary, thr, 255, cv::THRESH_BINARY);
  binary.convertTo(binary, CV_8U);
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < options_.min_area_px || area > options_.max_area_px) continue;
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    // Shape: second moments of the region -> equivalent ellipse.
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (int y = box.y; y < box.y + box.height; ++y) {
      const int* lab = labels.ptr<int>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        if (lab[x] != i) continue;
        sx += x;
        sy += y;
        sxx += double(x) * x;
        syy += double(y) * y;
        sxy += double(x) * y;
      }
    }
    const double mx = sx / area, my = sy / area;
    const double cxx = sxx / area - mx * mx + 1.0 / 12, cyy = syy / area - my * my + 1.0 / 12;
    const double cxy = sxy / area - mx * my;
    const double tr = cxx + cyy,
                 dt = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
    const double l1 = 0.5 * tr + dt, l2 = std::max(1e-6, 0.5 * tr - dt);
    if (area >= 12) {
      if (std::sqrt(l1 / l2) > options_.max_axis_ratio) continue;
      const double ellipse_area = 4 * M_PI * std::sqrt(l1 * l2);
      if (area < options_.min_fill * ellipse_area) continue;
    }
    const int m = options_.roi_margin_px + std::max(box.width, box.height) / 2;
    const cv::Rect roi(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m);
    const auto c = LocateSpotCentre(frame, roi, options_.centre);
    if (!c || c->peak < options_.min_peak) continue;
    candidates_.push_back({c->centre, double(box.width), double(box.height), c->peak});
  }

  // Interfering lights that do not move.
  std::vector<StaticLight> lights;
  std::vector<bool> is_static(candidates_.size(), false);
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    StaticLight l{candidates_[k].centre, 1};
    for (const StaticLight& old : lights_) {
      if ((old.position - l.position).norm() <= options_.static_radius_px) {
        l.frames = old.frames + 1;
        l.position = old.position;
      }
    }
    is_static[k] = l.frames >= options_.static_frames;
    lights.push_back(l);
  }
  lights_ = std::move(lights);

  int best = -1;
  if (!track_.empty() && frames_since_lamp_ < 10) {
    Eigen::Vector2d predicted = track_.back();
    if (track_.size() == 2) predicted += (track_[1] - track_[0]) * (1 + frames_since_lamp_);
    double best_d = options_.max_jump_px * (1 + frames_since_lamp_);
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      const double d = (candidates_[k].centre - predicted).norm();
      if (!is_static[k] && d < best_d) {
        best_d = d;
        best = static_cast<int>(k);
      }
    }
  }
  if (best < 0) {
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      if (is_static[k]) continue;
      if (best < 0 || candidates_[k].score > candidates_[best].score) best = static_cast<int>(k);
    }
  }
  if (best < 0) {
    ++frames_since_lamp_;
    return std::nullopt;
  }
  const LampSpot spot = candidates_[best];
  if (frames_since_lamp_ > 0) track_.clear();
  track_.push_back(spot.centre);
  if (track_.size() > 2) track_.erase(track_.begin());
  frames_since_lamp_ = 0;
  return spot;
}

}  // namespace skywatch
