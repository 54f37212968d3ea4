#include "engine/evidence/frame_ring.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace skywatch::evidence {
namespace {

std::size_t MatBytes(const cv::Mat& m) { return m.empty() ? 0 : m.total() * m.elemSize(); }

// True when no cv::Mat but the slot's refers to the pixels.
bool SoleOwner(const cv::Mat& m) { return m.u != nullptr && m.u->refcount == 1; }

}  // namespace

void FrameRingOptions::Check() const {
  if (!(seconds > 0) || seconds > 600)
    throw std::invalid_argument("evidence ring: seconds must be in (0, 600]");
  if (!(fps >= 0) || fps > 1000)
    throw std::invalid_argument("evidence ring: fps must be in [0, 1000]");
  if (max_bytes == 0) throw std::invalid_argument("evidence ring: max_bytes must be > 0");
}

FrameRing::FrameRing(FrameRingOptions options) : options_(options) {
  options_.Check();
  // Every frame: assume up to 100 fps for the slot count.
  const double rate = options_.fps > 0 ? options_.fps : 100;
  slots_.resize(static_cast<std::size_t>(std::ceil(options_.seconds * rate)) + 1);
}

bool FrameRing::Push(double t, std::int64_t frame_id, const cv::Mat& image) {
  if (image.empty()) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  if (count_ > 0) {
    const double newest = slots_[(head_ + slots_.size() - 1) % slots_.size()].t;
    if (t <= newest) return false;
    // One frame per 1/fps bin of rig time: 25 fps in gives 10 fps out
    // evenly (a minimum gap would give 8.3).
    if (options_.fps > 0 &&
        std::floor(t * options_.fps + 1e-6) <= std::floor(newest * options_.fps + 1e-6))
      return false;
  }
  RingFrame& slot = slots_[head_];
  if (!SoleOwner(slot.image) || slot.image.size() != image.size() ||
      slot.image.type() != image.type()) {
    slot.image = cv::Mat(image.size(), image.type());  // a reader keeps the old pixels
  }
  image.copyTo(slot.image);
  slot.t = t;
  slot.frame_id = frame_id;
  head_ = (head_ + 1) % slots_.size();
  if (count_ < slots_.size()) ++count_;
  // Age and memory bounds: drop from the oldest end.
  std::size_t held = 0;
  for (const RingFrame& s : slots_) held += MatBytes(s.image);
  while (count_ > 1) {
    RingFrame& oldest = slots_[(head_ + slots_.size() - count_) % slots_.size()];
    if (t - oldest.t <= options_.seconds && held <= options_.max_bytes) break;
    held -= MatBytes(oldest.image);
    oldest.image.release();
    --count_;
  }
  return true;
}

std::vector<RingFrame> FrameRing::Between(double from, double to) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RingFrame> out;
  for (std::size_t i = 0; i < count_; ++i) {
    const RingFrame& s = slots_[(head_ + slots_.size() - count_ + i) % slots_.size()];
    if (s.t >= from && s.t <= to) out.push_back(s);
  }
  return out;
}

double FrameRing::newest_t() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (count_ == 0) return -std::numeric_limits<double>::infinity();
  return slots_[(head_ + slots_.size() - 1) % slots_.size()].t;
}

std::size_t FrameRing::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_;
}

std::size_t FrameRing::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t held = 0;
  for (const RingFrame& s : slots_) held += MatBytes(s.image);
  return held;
}

}  // namespace skywatch::evidence
