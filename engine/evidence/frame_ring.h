#pragma once
// A short history of one camera's frames for evidence (docs/evidence.md):
// the newest `seconds` of frames, decimated to at most `fps`, in bounded
// memory. Push() copies the pixels into a slot it owns (a camera's buffer is
// reused by its source), reusing the slot's allocation unless a reader still
// holds it, so outside alerts the cost is one memcpy of the kept frames and
// no allocation. Readers get shallow cv::Mat copies: taking a clip copies no
// pixels, and a slot a reader holds is never overwritten (copy on write by
// the Mat's reference count). Thread-safe: one camera worker pushes, the
// evidence worker reads.
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <vector>

#include <opencv2/core.hpp>

namespace skywatch::evidence {

struct FrameRingOptions {
  double seconds = 12;  // history kept (>= the clip's pre-roll + post-roll)
  double fps = 10;      // frames kept per second at most (0: every frame)
  std::size_t max_bytes = std::size_t{256} << 20;  // per camera; the oldest go first
  void Check() const;                              // std::invalid_argument naming the field
};

struct RingFrame {
  double t = 0;  // rig seconds
  std::int64_t frame_id = -1;
  cv::Mat image;
};

class FrameRing {
 public:
  explicit FrameRing(FrameRingOptions options = {});

  // Keeps the first frame of each 1/fps bin of time (every frame at fps 0)
  // that is newer than the newest kept one. Returns whether it was kept.
  bool Push(double t, std::int64_t frame_id, const cv::Mat& image);
  // The kept frames with from <= t <= to, oldest first (shallow copies).
  std::vector<RingFrame> Between(double from, double to) const;
  double newest_t() const;  // -inf when empty
  std::size_t size() const;
  std::size_t bytes() const;  // pixel memory held by the slots (including reusable ones)
  std::size_t capacity() const { return slots_.size(); }  // slots: seconds x fps (+1)

 private:
  FrameRingOptions options_;
  mutable std::mutex mutex_;
  std::vector<RingFrame> slots_;
  std::size_t head_ = 0;   // next slot to write
  std::size_t count_ = 0;  // live frames, ending at head_ - 1
};

}  // namespace skywatch::evidence
