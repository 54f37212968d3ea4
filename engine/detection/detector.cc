#include "engine/detection/detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace skywatch {
namespace {

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("DetectorOptions.") + field + ": " + what);
}

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

// True when a BGR frame carries colour (thermal and grey footage decoded by
// FFmpeg as BGR has three equal channels).
bool HasColour(const cv::Mat& bgr) {
  std::vector<cv::Mat> c;
  cv::split(bgr, c);
  cv::Mat d1, d2;
  cv::absdiff(c[0], c[1], d1);
  cv::absdiff(c[1], c[2], d2);
  return cv::mean(d1)[0] + cv::mean(d2)[0] > 2.0;
}

}  // namespace

long Detector::MaskedCount(const cv::Mat& raw, const std::vector<RowSpan>& spans) const {
  if (mask_.empty()) return vibe_.foreground_count();
  long count = 0;
  for (int y = 0; y < raw.rows; ++y) {
    const RowSpan s = spans[y];
    const std::uint8_t* __restrict f = raw.ptr<std::uint8_t>(y);
    const std::uint8_t* __restrict m = mask_.ptr<std::uint8_t>(y);
    int row = 0;
    for (int x = s.begin; x < s.end; ++x) row += (f[x] & (m[x] ? 1 : 0));
    count += row;
  }
  return count;
}

void DetectorOptions::Check() const {
  vibe.Check();
  regions.Check();
  point_targets.Check();
  temporal.Check();
  Require(median_size == 1 || median_size == 3 || median_size == 5, "median_size",
          "must be 1 (off), 3 or 5");
  Require(reinit_foreground_fraction > 0 && reinit_foreground_fraction <= 1,
          "reinit_foreground_fraction", "must be in (0, 1]");
  Require(warmup_frames >= 0, "warmup_frames", "must be >= 0");
  Require(min_contrast >= 0, "min_contrast", "must be >= 0");
  Require(ring_px >= 1, "ring_px", "must be >= 1");
  Require(ring_rel >= 0, "ring_rel", "must be >= 0");
  Require(noise_floor > 0, "noise_floor", "must be > 0");
  Require(ghost_ratio >= 0, "ghost_ratio", "must be >= 0");
}

Detector::Detector(DetectorOptions options)
    : options_((options.Check(), options)), vibe_(options_.vibe), temporal_(options_.temporal) {}

void Detector::SetMask(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    throw InputError("mask: expected a non-empty 8-bit single-channel image");
  }
  mask_ = mask.clone();
  mask_area_ = cv::countNonZero(mask_);
}

cv::Mat Detector::Prepare(const cv::Mat& frame) {
  if (frame.empty() || frame.cols <= 0 || frame.rows <= 0) {
    throw InputError("frame is empty (zero size)");
  }
  if (frame.depth() != CV_8U ||
      (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4)) {
    throw InputError("frame: expected 8-bit mono, BGR or BGRA");
  }
  if (!mask_.empty() && (mask_.cols != frame.cols || mask_.rows != frame.rows)) {
    throw InputError("mask is " + SizeText(mask_) + " but the frames are " + SizeText(frame));
  }
  if (vibe_.initialized() && (frame.cols != vibe_.width() || frame.rows != vibe_.height())) {
    throw InputError("frame size changed from " + std::to_string(vibe_.width()) + "x" +
                     std::to_string(vibe_.height()) + " to " + SizeText(frame));
  }
  cv::Mat image;
  if (frame.channels() == 4) {
    cv::cvtColor(frame, image, cv::COLOR_BGRA2BGR);
  } else {
    image = frame;
  }
  if (!vibe_.initialized() && image.channels() == 3) {
    use_colour_ = options_.colour == ColourMode::kColour ||
                  (options_.colour == ColourMode::kAuto && HasColour(image));
  }
  if (image.channels() == 3 && !use_colour_) {
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    return grey;
  }
  return image;
}

std::vector<Candidate> Detector::Process(const cv::Mat& frame) {
  const cv::Mat image = Prepare(frame);
  ++stats_.frames;
  if (!vibe_.initialized()) {
    Initialize(image);
    return {};
  }
  vibe_.Apply(image);
  ++frames_since_init_;
  const cv::Mat& raw = vibe_.foreground();
  const std::vector<RowSpan>& spans = vibe_.foreground_spans();
  const int usable_area = mask_.empty() ? image.cols * image.rows : std::max(1, mask_area_);
  const bool global_change =
      MaskedCount(raw, spans) > options_.reinit_foreground_fraction * usable_area;
  if (options_.median_size == 3) {
    SparseBinaryMedian3x3(raw, mask_, spans, &filtered_, &filtered_spans_);
  } else {
    // The general path (5x5 median or none): whole-image passes.
    if (mask_.empty()) {
      raw.copyTo(foreground_);
    } else {
      cv::bitwise_and(raw, mask_, foreground_);
    }
    if (options_.median_size > 1) {
      cv::medianBlur(foreground_, filtered_, options_.median_size);
    } else {
      foreground_.copyTo(filtered_);
    }
    filtered_spans_.clear();
  }
  if (options_.point_targets.enabled && !global_change) {
    stats_.point_targets += RestorePointTargets(
        vibe_, image, previous_, mask_, options_.point_targets, &filtered_, &filtered_spans_);
  }
  if (options_.point_targets.enabled) image.copyTo(previous_);
  Regions regions;
  if (!global_change) {
    if (labels_.size() != filtered_.size()) labels_.create(filtered_.size(), CV_32SC1);
    // Ghost test per component first: a ghost next to the object that left
    // it would otherwise merge with it and pull its centre.
    const ComponentFilter not_a_ghost = [this, &image](const cv::Mat& labels, int label,
                                                       const Region& box) {
      const Member member = [label](int l) { return l == label; };
      Measurement m;
      if (!MeasureRegion(labels, box, member, image, &m) || !IsGhost(m)) return true;
      ++stats_.ghosts;
      AbsorbRegion(labels, box, member, image);
      return false;
    };
    regions = ExtractRegions(filtered_, options_.regions, labels_, filtered_spans_, not_a_ghost);
  }
  if (global_change || !regions.usable) {
    ++stats_.reinitializations;
    Initialize(image);
    return {};
  }
  stats_.raw_regions += static_cast<long>(regions.regions.size());
  std::vector<Candidate> measured;
  for (int i = 0; i < static_cast<int>(regions.regions.size()); ++i) {
    Measurement m;
    const Member member = [&regions, i](int label) { return regions.region_of_label[label] == i; };
    if (!MeasureRegion(regions.labels, regions.regions[i], member, image, &m)) continue;
    if (IsGhost(m)) {
      ++stats_.ghosts;
      AbsorbRegion(regions.labels, regions.regions[i], member, image);
      continue;
    }
    if (m.model_contrast < options_.min_contrast) {
      ++stats_.low_contrast;
      continue;
    }
    measured.push_back(m.candidate);
  }
  std::vector<bool> confirmed(measured.size(), true);
  if (options_.use_temporal_filter) {
    std::vector<TrackedPoint> points;
    for (const Candidate& c : measured) points.push_back({c.x, c.y, std::max(c.w, c.h)});
    confirmed = temporal_.Update(points);
    const std::vector<int>& ids = temporal_.ids();
    for (std::size_t i = 0; i < measured.size(); ++i) measured[i].tracklet = ids[i];
    HoldStoppedMovers();
  }
  std::vector<Candidate> out;
  if (frames_since_init_ <= options_.warmup_frames) return out;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    if (confirmed[i]) {
      out.push_back(measured[i]);
    } else {
      ++stats_.unconfirmed;
    }
  }
  stats_.candidates += static_cast<long>(out.size());
  return out;
}

void Detector::Initialize(const cv::Mat& image) {
  vibe_.Initialize(image);
  if (options_.point_targets.enabled) image.copyTo(previous_);
  temporal_.Reset();
  frames_since_init_ = 0;
  // The frame's small objects (pixels unlike their neighbourhood median, as
  // the foreground is: masked, median-filtered, merged into regions within the
  // size limits) are the temporal filter's observations of this frame, so a
  // UAV already in view is seen twice at the next frame, where it has moved
  // and is foreground, and is reported a frame earlier. Objects that do not
  // move are never foreground and their tracklets age out; fine texture gives
  // more components than a usable mask and no observation
  // (docs/detection.md, "Start-up").
  const cv::Mat& objects = vibe_.initial_objects();
  if (!options_.use_temporal_filter || objects.empty()) return;
  cv::Mat mask;
  cv::compare(objects, 0, mask, cv::CMP_GT);
  if (!mask_.empty()) cv::bitwise_and(mask, mask_, mask);
  if (options_.median_size > 1) cv::medianBlur(mask, mask, options_.median_size);
  if (labels_.size() != mask.size()) labels_.create(mask.size(), CV_32SC1);
  const Regions regions = ExtractRegions(mask, options_.regions, labels_);
  if (!regions.usable) return;
  std::vector<TrackedPoint> points;
  for (const Region& r : regions.regions) {
    points.push_back({0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1),
                      static_cast<double>(std::max(r.width(), r.height()))});
  }
  temporal_.Update(points);
}

void Detector::HoldStoppedMovers() {
  if (options_.vibe.absorb_after_frames <= 0) return;
  std::vector<cv::Rect> boxes;
  for (const TrackedPoint& p : temporal_.Held()) {
    // The blob and a margin: its outline wobbles by a pixel or two as it
    // hovers, and only pixels foreground for absorb_after_frames are affected.
    const int half = static_cast<int>(std::ceil(p.size)) + 2;
    boxes.emplace_back(static_cast<int>(std::lround(p.x)) - half,
                       static_cast<int>(std::lround(p.y)) - half, 2 * half + 1, 2 * half + 1);
  }
  vibe_.HoldFromAbsorption(std::move(boxes));
}

void Detector::AbsorbRegion(const cv::Mat& labels_mat, const Region& r, const Member& member,
                            const cv::Mat& image) {
  const cv::Rect roi(r.x0, r.y0, r.width(), r.height());
  cv::Mat which(roi.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < roi.height; ++y) {
    const int* labels = labels_mat.ptr<int>(roi.y + y) + roi.x;
    const std::uint8_t* fg = filtered_.ptr<std::uint8_t>(roi.y + y) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      // The raw foreground too: the median filter trims the ghost's rim.
      if (fg[x] && labels[x] > 0 && member(labels[x])) which.at<std::uint8_t>(y, x) = 255;
    }
  }
  cv::dilate(which, which, cv::Mat());
  cv::bitwise_and(which, vibe_.foreground()(roi), which);
  // ... but not into another component (an object beside the ghost).
  for (int y = 0; y < roi.height; ++y) {
    const int* labels = labels_mat.ptr<int>(roi.y + y) + roi.x;
    const std::uint8_t* fg = filtered_.ptr<std::uint8_t>(roi.y + y) + roi.x;
    std::uint8_t* w = which.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (fg[x] && labels[x] > 0 && !member(labels[x])) w[x] = 0;
    }
  }
  vibe_.Absorb(image, roi, which);
}

bool Detector::MeasureRegion(const cv::Mat& labels_mat, const Region& r, const Member& member,
                             const cv::Mat& image, Measurement* m) const {
  Candidate* out = &m->candidate;
  const int channels = image.channels();
  const int size = std::max(r.width(), r.height());
  const int ring =
      static_cast<int>(std::ceil(std::max(options_.ring_px, options_.ring_rel * size)));
  const int x0 = std::max(0, r.x0 - ring), x1 = std::min(image.cols - 1, r.x1 + ring);
  const int y0 = std::max(0, r.y0 - ring), y1 = std::min(image.rows - 1, r.y1 + ring);
  double sw = 0, swx = 0, swy = 0;
  double ring_sum2 = 0;
  long ring_n = 0;
  double member_i = 0, member_b = 0, ring_i = 0;  // frame / model values (mean over channels)
  int area = 0;
  // The median of the samples, not their mean: stale samples (a ghost's
  // rim, a slow target's trail) do not pull it. Per row and channel.
  const int span = x1 - x0 + 1;
  std::vector<float> medians(static_cast<std::size_t>(channels) * std::max(span, 0));
  for (int y = y0; y <= y1; ++y) {
    for (int c = 0; c < channels; ++c) {
      vibe_.BackgroundMedians(y, x0, x1 + 1, c,
                              medians.data() + static_cast<std::size_t>(c) * span);
    }
    const std::uint8_t* px = image.ptr<std::uint8_t>(y);
    const int* labels = labels_mat.ptr<int>(y);
    const std::uint8_t* fg = filtered_.ptr<std::uint8_t>(y);
    const std::uint8_t* raw_fg = vibe_.foreground().ptr<std::uint8_t>(y);
    const std::uint8_t* mask = mask_.empty() ? nullptr : mask_.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      if (mask && !mask[x]) continue;
      const bool inside = fg[x] && labels[x] > 0 && member(labels[x]);
      if (!inside && (fg[x] || raw_fg[x])) continue;  // other foreground: neither
      double diff = 0, value = 0, model = 0;
      for (int c = 0; c < channels; ++c) {
        const double v = px[x * channels + c];
        const double b = medians[static_cast<std::size_t>(c) * span + (x - x0)];
        value += v;
        model += b;
        diff += std::abs(v - b);
      }
      diff /= channels;
      value /= channels;
      model /= channels;
      if (inside) {
        member_i += value;
        member_b += model;
        sw += diff;
        swx += diff * x;
        swy += diff * y;
        ++area;
      } else {
        ring_sum2 += diff * diff;
        ring_i += value;
        ++ring_n;
      }
    }
  }
  if (area == 0) return false;
  if (sw > 0) {
    out->x = swx / sw;
    out->y = swy / sw;
  } else {
    out->x = 0.5 * (r.x0 + r.x1);
    out->y = 0.5 * (r.y0 + r.y1);
  }
  out->w = r.width();
  out->h = r.height();
  out->area = area;
  const double signal = sw / area;
  const double noise = ring_n > 0 ? std::sqrt(ring_sum2 / ring_n) : 0.0;
  m->model_contrast = signal / std::max(noise, options_.noise_floor);
  out->score = m->model_contrast;
  if (ring_n > 0) {
    const double ring_mean = ring_i / ring_n;
    m->frame_step = std::abs(member_i / area - ring_mean);
    m->model_step = std::abs(member_b / area - ring_mean);
  } else {
    m->frame_step = 1;  // no surroundings to compare with: not a ghost
    m->model_step = 0;
  }
  return true;
}

}  // namespace skywatch
