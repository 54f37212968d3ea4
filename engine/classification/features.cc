#include "engine/classification/features.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace skywatch {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("FeatureOptions.") + field + ": " + what);
}

// Removes the least-squares line.
std::vector<double> Detrend(const std::vector<double>& s) {
  const int n = static_cast<int>(s.size());
  double mt = 0.5 * (n - 1), ms = 0;
  for (double v : s) ms += v;
  ms /= n;
  double stt = 0, sts = 0;
  for (int i = 0; i < n; ++i) {
    stt += (i - mt) * (i - mt);
    sts += (i - mt) * (s[i] - ms);
  }
  const double slope = stt > 0 ? sts / stt : 0;
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i) out[i] = s[i] - ms - slope * (i - mt);
  return out;
}

// Hann window and DFT twiddles of length n (per thread, computed once per n).
struct SpectrumTables {
  std::vector<double> hann, cos, sin;  // cos/sin[k * n + i] of 2 pi k i / n, k <= n / 2
  double window_ms = 0;
};

const SpectrumTables& TablesFor(int n) {
  thread_local std::map<int, SpectrumTables> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  SpectrumTables t;
  t.hann.resize(n);
  for (int i = 0; i < n; ++i) {
    t.hann[i] = 0.5 - 0.5 * std::cos(2 * kPi * i / (n - 1));
    t.window_ms += t.hann[i] * t.hann[i] / n;
  }
  const int bins = n / 2 + 1;
  t.cos.resize(static_cast<std::size_t>(bins) * n);
  t.sin.resize(static_cast<std::size_t>(bins) * n);
  for (int k = 0; k < bins; ++k) {
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * static_cast<double>((static_cast<long>(k) * i) % n) / n;
      t.cos[static_cast<std::size_t>(k) * n + i] = std::cos(a);
      t.sin[static_cast<std::size_t>(k) * n + i] = std::sin(a);
    }
  }
  return cache.emplace(n, std::move(t)).first->second;
}

// One-sided power spectrum of the detrended, Hann-windowed series (bins
// 0..n/2) and the window's mean square.
std::vector<double> PowerSpectrum(const std::vector<double>& series, double* window_ms) {
  const int n = static_cast<int>(series.size());
  const SpectrumTables& t = TablesFor(n);
  std::vector<double> d = Detrend(series);
  for (int i = 0; i < n; ++i) d[i] *= t.hann[i];
  *window_ms = t.window_ms;
  std::vector<double> power(n / 2 + 1, 0.0);
  for (int k = 0; k <= n / 2; ++k) {
    const double* c = &t.cos[static_cast<std::size_t>(k) * n];
    const double* sn = &t.sin[static_cast<std::size_t>(k) * n];
    double re = 0, im = 0;
    for (int i = 0; i < n; ++i) {
      re += d[i] * c[i];
      im -= d[i] * sn[i];
    }
    // One-sided: interior bins count twice.
    const bool interior = k > 0 && !(n % 2 == 0 && k == n / 2);
    power[k] = (re * re + im * im) * (interior ? 2.0 : 1.0);
  }
  return power;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

double StdDev(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

void FeatureOptions::Check() const {
  Require(window_frames >= 8 && window_frames <= 256, "window_frames", "must be in [8, 256]");
  Require(min_observations >= 4 && min_observations <= window_frames, "min_observations",
          "must be in [4, window_frames]");
  Require(fps > 0, "fps", "must be > 0");
  Require(band_lo_hz >= 0 && band_hi_hz > band_lo_hz, "band_hi_hz", "must be > band_lo_hz >= 0");
  Require(edge_margin_px >= 0, "edge_margin_px", "must be >= 0");
  Require(edge_margin_rel >= 0, "edge_margin_rel", "must be >= 0");
}

const std::array<const char*, kNumFeatures>& FeatureNames() {
  static const std::array<const char*, kNumFeatures> names = {"log_size",
                                                              "log_area",
                                                              "size_change",
                                                              "area_cv",
                                                              "fill",
                                                              "aspect",
                                                              "polarity",
                                                              "log_contrast",
                                                              "log_score",
                                                              "contrast_cv",
                                                              "area_band_fraction",
                                                              "area_band_amplitude",
                                                              "signal_band_fraction",
                                                              "signal_band_amplitude",
                                                              "log_speed",
                                                              "log_relative_speed",
                                                              "curvature",
                                                              "straightness",
                                                              "jitter",
                                                              "speed_cv",
                                                              "entered_from_edge"};
  return names;
}

PatchMeasure MeasurePatch(const cv::Mat& grey, const Candidate& c) {
  CV_Assert(grey.depth() == CV_8U &&
            (grey.channels() == 1 || grey.channels() == 3 || grey.channels() == 4));
  const int channels = grey.channels();
  // Grey level of a pixel (BGR: ITU-R BT.601 luma, as cv::COLOR_BGR2GRAY).
  auto level = [channels](const std::uint8_t* row, int x) -> int {
    if (channels == 1) return row[x];
    const std::uint8_t* p = row + x * channels;
    return (p[0] * 1868 + p[1] * 9617 + p[2] * 4899 + 8192) >> 14;
  };
  PatchMeasure m;
  const double size = std::max(c.w, c.h);
  const int ring = static_cast<int>(std::ceil(std::max(3.0, 0.5 * size)));
  // Box of the candidate: centre +- half the box, pixel centres are integers.
  const int bx0 = std::max(0, static_cast<int>(std::floor(c.x - 0.5 * c.w + 0.5)));
  const int by0 = std::max(0, static_cast<int>(std::floor(c.y - 0.5 * c.h + 0.5)));
  const int bx1 = std::min(grey.cols - 1, static_cast<int>(std::ceil(c.x + 0.5 * c.w - 0.5)));
  const int by1 = std::min(grey.rows - 1, static_cast<int>(std::ceil(c.y + 0.5 * c.h - 0.5)));
  if (bx1 < bx0 || by1 < by0) return m;
  const int rx0 = std::max(0, bx0 - ring), ry0 = std::max(0, by0 - ring);
  const int rx1 = std::min(grey.cols - 1, bx1 + ring), ry1 = std::min(grey.rows - 1, by1 + ring);
  // Ring pixels, subsampled to about 400.
  const long ring_area = static_cast<long>(rx1 - rx0 + 1) * (ry1 - ry0 + 1) -
                         static_cast<long>(bx1 - bx0 + 1) * (by1 - by0 + 1);
  const int step = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(ring_area) / 400.0)));
  std::vector<int> samples;
  samples.reserve(512);
  for (int y = ry0; y <= ry1; y += step) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = rx0; x <= rx1; x += step) {
      if (x >= bx0 && x <= bx1 && y >= by0 && y <= by1) continue;
      samples.push_back(level(row, x));
    }
  }
  if (samples.size() < 4) return m;
  const auto mid = samples.begin() + static_cast<long>(samples.size() / 2);
  std::nth_element(samples.begin(), mid, samples.end());
  m.sky = *mid;
  // Robust ring sigma: median absolute deviation.
  std::vector<int> dev(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) dev[i] = std::abs(samples[i] - *mid);
  const auto dmid = dev.begin() + static_cast<long>(dev.size() / 2);
  std::nth_element(dev.begin(), dmid, dev.end());
  const double sigma = std::max(1.0, 1.4826 * *dmid);
  const int box_step =
      std::max(1, static_cast<int>(std::sqrt((bx1 - bx0 + 1.0) * (by1 - by0 + 1.0) / 1600.0)));
  double bright = 0, dark = 0, signal = 0;
  for (int y = by0; y <= by1; y += box_step) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y);
    for (int x = bx0; x <= bx1; x += box_step) {
      const double d = level(row, x) - m.sky;
      bright = std::max(bright, d);
      dark = std::max(dark, -d);
      if (std::abs(d) > 3 * sigma) signal += std::abs(d);
    }
  }
  m.bright = bright;
  m.dark = dark;
  m.polarity = (bright - dark) / (bright + dark + 1.0);
  m.signal = signal * box_step * box_step;
  return m;
}

double BandPowerFraction(const std::vector<double>& series, double fps, double lo_hz,
                         double hi_hz) {
  const int n = static_cast<int>(series.size());
  if (n < 4) return 0;
  double wms = 0;
  const std::vector<double> p = PowerSpectrum(series, &wms);
  double total = 0, band = 0;
  for (int k = 1; k < static_cast<int>(p.size()); ++k) {
    const double f = k * fps / n;
    total += p[k];
    if (f >= lo_hz && f <= hi_hz) band += p[k];
  }
  // Relative to the series' scale: rounding noise of a constant is no power.
  double scale = 0;
  for (double v : series) scale = std::max(scale, std::abs(v));
  if (total <= 1e-18 * std::max(1.0, scale * scale) * n * n) return 0;
  return band / total;
}

double BandAmplitude(const std::vector<double>& series, double fps, double lo_hz, double hi_hz) {
  const int n = static_cast<int>(series.size());
  if (n < 4) return 0;
  double wms = 0;
  const std::vector<double> p = PowerSpectrum(series, &wms);
  double band = 0;
  for (int k = 1; k < static_cast<int>(p.size()); ++k) {
    const double f = k * fps / n;
    if (f >= lo_hz && f <= hi_hz) band += p[k];
  }
  // Parseval: mean square of the windowed series = sum(one-sided power) / n^2;
  // divided by the window's mean square for the unwindowed amplitude.
  return std::sqrt(band / (static_cast<double>(n) * n) / std::max(wms, 1e-12));
}

double PathCurvature(const std::vector<double>& xs, const std::vector<double>& ys,
                     double min_chord_px) {
  const int n = static_cast<int>(std::min(xs.size(), ys.size()));
  double sum = 0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    // The first j whose chord from i reaches min_chord_px, then the same from j.
    int j = i + 1;
    while (j < n && std::hypot(xs[j] - xs[i], ys[j] - ys[i]) < min_chord_px) ++j;
    int k = j + 1;
    while (k < n && std::hypot(xs[k] - xs[j], ys[k] - ys[j]) < min_chord_px) ++k;
    if (k >= n) break;
    const double a = std::hypot(xs[j] - xs[i], ys[j] - ys[i]);
    const double b = std::hypot(xs[k] - xs[j], ys[k] - ys[j]);
    const double c = std::hypot(xs[k] - xs[i], ys[k] - ys[i]);
    const double cross = (xs[j] - xs[i]) * (ys[k] - ys[i]) - (ys[j] - ys[i]) * (xs[k] - xs[i]);
    sum += 2.0 * std::abs(cross) / (a * b * c);  // 4 * area / (a b c)
    ++count;
  }
  return count ? sum / count : 0.0;
}

bool AtImageEdge(const Candidate& c, int width, int height, const FeatureOptions& options) {
  const double size = std::max(c.w, c.h);
  const double margin = options.edge_margin_px + options.edge_margin_rel * size;
  return c.x - 0.5 * c.w < margin || c.y - 0.5 * c.h < margin ||
         c.x + 0.5 * c.w > width - 1 - margin || c.y + 0.5 * c.h > height - 1 - margin;
}

void TrackletHistory::Add(const TrackletObservation& o, int window_frames) {
  window_.push_back(o);
  ++observations_;
  while (!window_.empty() && window_.front().frame <= o.frame - window_frames) window_.pop_front();
}

bool TrackletHistory::Features(const FeatureOptions& options, FeatureVector* out) const {
  const int n = static_cast<int>(window_.size());
  if (n < options.min_observations) return false;
  std::vector<double> size, area, fill, aspect, polarity, contrast, score;
  for (const TrackletObservation& o : window_) {
    const Candidate& c = o.candidate;
    const double s = std::max({c.w, c.h, 1.0});
    size.push_back(s);
    area.push_back(std::max(1, c.area));
    fill.push_back(std::min(1.0, c.area / std::max(1.0, c.w * c.h)));
    aspect.push_back(std::min(c.w, c.h) / s);
    polarity.push_back(o.patch.polarity);
    contrast.push_back(std::max(o.patch.bright, o.patch.dark));
    score.push_back(std::max(c.score, 1e-3));
  }
  // Uniform per-frame series from the first observation of the window to the
  // last, missing frames linearly interpolated.
  const long f0 = window_.front().frame, f1 = window_.back().frame;
  const int len = static_cast<int>(f1 - f0 + 1);
  std::vector<double> log_area(len), log_signal(len), xs(len), ys(len), log_size(len);
  {
    int j = 0;
    for (int t = 0; t < len; ++t) {
      const long f = f0 + t;
      while (j + 1 < n && window_[j + 1].frame <= f) ++j;
      const TrackletObservation& a = window_[j];
      const TrackletObservation& b = window_[std::min(j + 1, n - 1)];
      const double u =
          b.frame > a.frame ? static_cast<double>(f - a.frame) / (b.frame - a.frame) : 0.0;
      auto lerp = [u](double p, double q) { return p + u * (q - p); };
      log_area[t] =
          lerp(std::log(std::max(1, a.candidate.area)), std::log(std::max(1, b.candidate.area)));
      log_signal[t] = lerp(std::log1p(a.patch.signal), std::log1p(b.patch.signal));
      log_size[t] = lerp(std::log(std::max({a.candidate.w, a.candidate.h, 1.0})),
                         std::log(std::max({b.candidate.w, b.candidate.h, 1.0})));
      xs[t] = lerp(a.candidate.x, b.candidate.x);
      ys[t] = lerp(a.candidate.y, b.candidate.y);
    }
  }
  const double mean_size = Mean(size);
  const double fps = options.fps;
  FeatureVector& v = *out;
  v[kLogSize] = std::log(mean_size);
  v[kLogArea] = std::log(Mean(area));
  {
    // Slope of log size per second (least squares).
    const double mt = 0.5 * (len - 1), ms = Mean(log_size);
    double stt = 0, sts = 0;
    for (int t = 0; t < len; ++t) {
      stt += (t - mt) * (t - mt);
      sts += (t - mt) * (log_size[t] - ms);
    }
    v[kSizeChange] = stt > 0 ? std::abs(sts / stt) * fps : 0;
  }
  v[kAreaCv] = StdDev(area) / Mean(area);
  v[kFill] = Mean(fill);
  v[kAspect] = Mean(aspect);
  v[kPolarity] = Mean(polarity);
  const double mean_contrast = Mean(contrast);
  v[kLogContrast] = std::log1p(mean_contrast);
  v[kLogScore] = std::log(Mean(score));
  v[kContrastCv] = StdDev(contrast) / (mean_contrast + 1.0);
  v[kAreaBandFraction] = BandPowerFraction(log_area, fps, options.band_lo_hz, options.band_hi_hz);
  v[kAreaBandAmplitude] = BandAmplitude(log_area, fps, options.band_lo_hz, options.band_hi_hz);
  v[kSignalBandFraction] =
      BandPowerFraction(log_signal, fps, options.band_lo_hz, options.band_hi_hz);
  v[kSignalBandAmplitude] = BandAmplitude(log_signal, fps, options.band_lo_hz, options.band_hi_hz);
  // Kinematics on 3-frame smoothed positions.
  std::vector<double> sx(len), sy(len);
  for (int t = 0; t < len; ++t) {
    const int a = std::max(0, t - 1), b = std::min(len - 1, t + 1);
    sx[t] = (xs[a] + xs[t] + xs[b]) / 3.0;
    sy[t] = (ys[a] + ys[t] + ys[b]) / 3.0;
  }
  double path = 0;
  for (int t = 1; t < len; ++t) path += std::hypot(sx[t] - sx[t - 1], sy[t] - sy[t - 1]);
  const double net = std::hypot(sx[len - 1] - sx[0], sy[len - 1] - sy[0]);
  const double duration = std::max(1, len - 1) / fps;
  const double speed = std::hypot(xs[len - 1] - xs[0], ys[len - 1] - ys[0]) / duration;
  v[kLogSpeed] = std::log1p(speed);
  v[kLogRelativeSpeed] = std::log1p(speed / mean_size);
  v[kCurvature] = std::log1p(mean_size * PathCurvature(sx, sy, std::max(2.0, 0.25 * mean_size)));
  v[kStraightness] = path > 1e-9 ? net / path : 0.0;
  {
    // Quadratic fit of x(t), y(t): residual RMS over the size.
    double s[5] = {0, 0, 0, 0, 0};
    const double tm = 0.5 * (len - 1);
    for (int t = 0; t < len; ++t) {
      const double u = (t - tm) / std::max(1.0, tm);
      double p = 1;
      for (double& si : s) {
        si += p;
        p *= u;
      }
    }
    auto residual = [&](const std::vector<double>& q) {
      double r0 = 0, r1 = 0, r2 = 0;
      for (int t = 0; t < len; ++t) {
        const double u = (t - tm) / std::max(1.0, tm);
        r0 += q[t];
        r1 += q[t] * u;
        r2 += q[t] * u * u;
      }
      // Normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4] c = r (Cramer).
      const cv::Matx33d m(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
      const double det = cv::determinant(m);
      cv::Vec3d c(0, 0, 0);
      if (std::abs(det) > 1e-12) c = m.inv() * cv::Vec3d(r0, r1, r2);
      double e = 0;
      for (int t = 0; t < len; ++t) {
        const double u = (t - tm) / std::max(1.0, tm);
        const double d = q[t] - (c[0] + c[1] * u + c[2] * u * u);
        e += d * d;
      }
      return e / len;
    };
    v[kJitter] = std::sqrt(residual(xs) + residual(ys)) / mean_size;
  }
  {
    // Speed over 5-frame chords (centred), its variation.
    std::vector<double> speeds;
    for (int t = 0; t + 5 < len; ++t) {
      speeds.push_back(std::hypot(xs[t + 5] - xs[t], ys[t + 5] - ys[t]) * fps / 5.0);
    }
    v[kSpeedCv] =
        speeds.size() >= 2 ? StdDev(speeds) / (Mean(speeds) + fps * 0.05 * mean_size) : 0.0;
  }
  v[kEnteredFromEdge] = entered_from_edge_ ? 1.0 : 0.0;
  return true;
}

TrackletFeatureTracker::TrackletFeatureTracker(FeatureOptions options, int forget_after_frames)
    : options_(options), forget_after_frames_(forget_after_frames) {
  options_.Check();
  if (forget_after_frames_ < 1) {
    throw std::invalid_argument("TrackletFeatureTracker: forget_after_frames must be >= 1");
  }
}

void TrackletFeatureTracker::Process(const cv::Mat& frame, const std::vector<Candidate>& candidates,
                                     std::vector<char>* has_features,
                                     std::vector<FeatureVector>* features) {
  ++frame_;
  has_features->assign(candidates.size(), 0);
  features->resize(candidates.size());
  if (!candidates.empty()) {
    if (frame.empty() || frame.depth() != CV_8U ||
        (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4)) {
      throw std::invalid_argument(
          "TrackletFeatureTracker: expected an 8-bit mono, BGR or BGRA frame");
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (c.tracklet < 0) continue;
    auto it = tracklets_.find(c.tracklet);
    if (it == tracklets_.end()) {
      it = tracklets_
               .emplace(c.tracklet, TrackletHistory(c.tracklet, AtImageEdge(c, frame.cols,
                                                                            frame.rows, options_)))
               .first;
    }
    TrackletObservation o;
    o.frame = frame_;
    o.candidate = c;
    o.patch = MeasurePatch(frame, c);
    it->second.Add(o, options_.window_frames);
    (*has_features)[i] = it->second.Features(options_, &(*features)[i]) ? 1 : 0;
  }
  for (auto it = tracklets_.begin(); it != tracklets_.end();) {
    if (frame_ - it->second.last_frame() > forget_after_frames_) {
      it = tracklets_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace skywatch
