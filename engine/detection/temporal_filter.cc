#include "engine/detection/temporal_filter.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace skywatch {
namespace {

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("TemporalOptions.") + field + ": " + what);
}

int PopCount(std::uint32_t bits) { return static_cast<int>(std::bitset<32>(bits).count()); }

}  // namespace

void TemporalOptions::Check() const {
  Require(window >= 1 && window <= 32, "window", "must be in [1, 32]");
  Require(confirm_hits >= 1 && confirm_hits <= window, "confirm_hits", "must be in [1, window]");
  Require(max_misses >= 0, "max_misses", "must be >= 0");
  Require(gate_px > 0, "gate_px", "must be > 0");
  Require(gate_rel >= 0, "gate_rel", "must be >= 0");
  Require(max_incoherence > 0, "max_incoherence", "must be > 0");
  Require(hold_frames >= 0, "hold_frames", "must be >= 0");
  Require(hold_travel_rel >= 0, "hold_travel_rel", "must be >= 0");
}

TemporalFilter::TemporalFilter(TemporalOptions options) : options_(options) { options_.Check(); }

std::vector<bool> TemporalFilter::Update(const std::vector<TrackedPoint>& points) {
  const std::uint32_t window_mask =
      options_.window >= 32 ? 0xffffffffu : ((1u << options_.window) - 1u);
  // Predict.
  for (Tracklet& t : tracklets_) {
    t.x += t.vx;
    t.y += t.vy;
    t.hit_bits = (t.hit_bits << 1) & window_mask;
    if (t.still_frames < options_.hold_frames + 1) ++t.still_frames;
  }
  // Greedy association, closest pairs first.
  std::vector<std::tuple<double, int, int>> pairs;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    for (int j = 0; j < static_cast<int>(tracklets_.size()); ++j) {
      const Tracklet& t = tracklets_[j];
      const double d = std::hypot(points[i].x - t.x, points[i].y - t.y);
      const double gate = options_.gate_px + options_.gate_rel * std::max(t.size, points[i].size);
      if (d <= gate) pairs.emplace_back(d, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_of_point(points.size(), -1);
  std::vector<bool> track_taken(tracklets_.size(), false);
  for (const auto& [d, i, j] : pairs) {
    if (track_of_point[i] >= 0 || track_taken[j]) continue;
    track_of_point[i] = j;
    track_taken[j] = true;
  }
  // Frames of the window before the (re)start could hold no hit: over the
  // frames seen so far the same hit rate is asked for, at least two hits
  // (docs/detection.md, "Start-up").
  frames_seen_ = std::min(frames_seen_ + 1, options_.window);
  const int needed_hits =
      std::max(std::min(2, options_.confirm_hits),
               (options_.confirm_hits * frames_seen_ + options_.window - 1) / options_.window);
  std::vector<bool> confirmed(points.size(), false);
  ids_.assign(points.size(), -1);
  constexpr double kAlpha = 0.6, kBeta = 0.2, kResidualRate = 0.3;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    const int j = track_of_point[i];
    if (j < 0) continue;
    Tracklet& t = tracklets_[j];
    const double rx = points[i].x - t.x, ry = points[i].y - t.y;
    if (t.hits == 1) {
      // Second hit: the velocity is the displacement since the first per frame
      // (two-point initialisation). Its prediction had no velocity to test, so
      // the hit says nothing about coherence and adds no residual.
      t.x = points[i].x;
      t.y = points[i].y;
      t.vx = rx / (t.misses + 1);
      t.vy = ry / (t.misses + 1);
    } else {
      const double norm = (rx * rx + ry * ry) / std::pow(t.size + options_.gate_px, 2);
      t.residual2 = (1 - kResidualRate) * t.residual2 + kResidualRate * norm;
      t.x += kAlpha * rx;
      t.y += kAlpha * ry;
      t.vx += kBeta * rx;
      t.vy += kBeta * ry;
    }
    t.size = 0.7 * t.size + 0.3 * points[i].size;
    if (std::hypot(t.x - t.anchor_x, t.y - t.anchor_y) >
        options_.hold_travel_rel * t.size + options_.gate_px) {
      t.anchor_x = t.x;
      t.anchor_y = t.y;
      t.still_frames = 0;
      t.mover = true;
    }
    t.hit_bits |= 1u;
    t.misses = 0;
    ++t.hits;
    ids_[i] = t.id;
    confirmed[i] =
        PopCount(t.hit_bits) >= needed_hits && std::sqrt(t.residual2) <= options_.max_incoherence;
  }
  // Age out unmatched tracklets, start new ones.
  std::vector<Tracklet> kept;
  for (int j = 0; j < static_cast<int>(tracklets_.size()); ++j) {
    Tracklet& t = tracklets_[j];
    if (!track_taken[j]) {
      ++t.misses;
      // A coasting tracklet keeps its position but not a runaway velocity.
      t.vx *= 0.5;
      t.vy *= 0.5;
    }
    if (t.misses <= options_.max_misses) kept.push_back(t);
  }
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (track_of_point[i] >= 0) continue;
    Tracklet t;
    t.x = points[i].x;
    t.y = points[i].y;
    t.size = points[i].size;
    t.anchor_x = t.x;
    t.anchor_y = t.y;
    t.id = next_id_++;
    ids_[i] = t.id;
    kept.push_back(t);
    confirmed[i] = needed_hits <= 1;
  }
  tracklets_ = std::move(kept);
  return confirmed;
}

std::vector<TrackedPoint> TemporalFilter::Held() const {
  std::vector<TrackedPoint> held;
  if (options_.hold_frames == 0) return held;
  for (const Tracklet& t : tracklets_) {
    if (t.mover && t.misses == 0 && t.hits > options_.confirm_hits &&
        t.still_frames <= options_.hold_frames) {
      held.push_back({t.x, t.y, t.size});
    }
  }
  return held;
}

}  // namespace skywatch
