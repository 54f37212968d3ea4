#include "engine/pipeline/synchronizer.h"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace skywatch {

void SynchronizerOptions::Check() const {
  if (tolerance < 0) throw std::invalid_argument("SynchronizerOptions.tolerance must be >= 0");
  if (frame_id_wrap < 0 || frame_id_wrap == 1 || (frame_id_skips_zero && frame_id_wrap == 2))
    throw std::invalid_argument("SynchronizerOptions.frame_id_wrap must be 0 or >= 2");
  if (max_wait < 0) throw std::invalid_argument("SynchronizerOptions.max_wait must be >= 0");
  if (align_window < 0)
    throw std::invalid_argument("SynchronizerOptions.align_window must be >= 0");
  if (max_open_sets < 1)
    throw std::invalid_argument("SynchronizerOptions.max_open_sets must be >= 1");
  if (clock_step != 0 && clock_step <= tolerance)
    throw std::invalid_argument("SynchronizerOptions.clock_step must be 0 or above the tolerance");
}

Synchronizer::Synchronizer(int num_cameras, SynchronizerOptions options)
    : options_(options), cameras_(static_cast<size_t>(std::max(num_cameras, 0))) {
  options_.Check();
  if (num_cameras < 1 || num_cameras > kMaxCameras) {
    throw std::invalid_argument("Synchronizer: number of cameras must be in [1, " +
                                std::to_string(kMaxCameras) + "]");
  }
}

void Synchronizer::SetActive(int camera, bool active) {
  CameraSync& cam = cameras_.at(camera);
  if (active && !cam.active) cam.align = true;  // back from a fault: its ids restarted
  cam.active = active;
}

bool Synchronizer::CanAccept(int camera) const {
  return cameras_.at(camera).pending < options_.max_open_sets;
}

std::int64_t Synchronizer::IdResidue(std::int64_t raw_id) const {
  if (options_.frame_id_wrap == 0) return raw_id;
  const std::int64_t modulus = options_.frame_id_wrap - (options_.frame_id_skips_zero ? 1 : 0);
  const std::int64_t v = (options_.frame_id_skips_zero ? raw_id - 1 : raw_id) % modulus;
  return v < 0 ? v + modulus : v;
}

std::int64_t Synchronizer::UnwrapFrameId(std::int64_t raw_id, std::int64_t offset) {
  // Ids live in [0, modulus) after removing the unused 0; the key is the
  // value congruent to the id (plus the camera's offset) that is nearest to
  // the largest key so far, which is the same for every camera (no
  // per-camera unwrapping state, so a camera that joins after a wrap gets
  // the same keys as the others).
  const std::int64_t v = IdResidue(raw_id);
  std::int64_t key = v + offset;
  if (options_.frame_id_wrap != 0 && reference_key_) {
    const std::int64_t modulus = options_.frame_id_wrap - (options_.frame_id_skips_zero ? 1 : 0);
    const std::int64_t ref = *reference_key_ - offset;  // in the camera's own id space
    const std::int64_t base = ref - (((ref % modulus) + modulus) % modulus);
    std::int64_t local = base + v;
    for (std::int64_t candidate : {base + v - modulus, base + v + modulus}) {
      if (std::llabs(candidate - ref) < std::llabs(local - ref)) local = candidate;
    }
    key = local + offset;
  }
  reference_key_ = reference_key_ ? std::max(*reference_key_, key) : key;
  return key;
}

// The offset that gives `frame` the key of the trigger it belongs to: that
// of the set (open or just emitted) whose earliest arrival is nearest its
// own within align_window, else the key after the largest so far.
std::int64_t Synchronizer::AlignedOffset(const Frame& frame) const {
  std::optional<std::int64_t> key;
  TimeNs best = options_.align_window + 1;
  const auto consider = [&](std::int64_t k, TimeNs arrival) {
    const TimeNs d = std::llabs(arrival - frame.arrival);
    if (d < best) {
      best = d;
      key = k;
    }
  };
  for (const OpenSet& o : open_) {
    if (!o.set.Has(frame.camera)) consider(o.set.key, o.set.earliest_arrival);
  }
  for (const Emitted& e : emitted_) consider(e.key, e.earliest_arrival);
  if (!key && reference_key_) key = *reference_key_ + 1;
  return key ? *key - IdResidue(frame.frame_id) : 0;
}
void Synchronizer::Insert(OpenSet open) {
  auto it = std::upper_bound(open_.begin(), open_.end(), open.set.key,
                             [](std::int64_t key, const OpenSet& o) { return key < o.set.key; });
  open_.insert(it, std::move(open));
}

bool Synchronizer::Add(Frame frame, TimeNs now) {
  const int c = frame.camera;
  if (c < 0 || c >= num_cameras()) {
    throw std::invalid_argument("Synchronizer::Add: camera index " + std::to_string(c) +
                                " out of range");
  }
  CameraSync& cam = cameras_[c];
  OpenSet* target = nullptr;
  std::int64_t key = 0;
  if (options_.mode == SyncMode::kFrameId) {
    if (options_.align_frame_ids && cam.align) {
      cam.offset = AlignedOffset(frame);
      cam.align = false;
    }
    key = UnwrapFrameId(frame.frame_id, cam.offset);
    if (last_emitted_key_ && key <= *last_emitted_key_) {
      ++cam.late;
      ++counters_.late_frames;
      return false;
    }
    for (OpenSet& o : open_) {
      if (o.set.key == key) target = &o;
    }
    if (target && target->set.Has(c)) {
      ++counters_.duplicate_frames;
      return false;
    }
    cam.last_key = cam.last_key ? std::max(*cam.last_key, key) : key;
  } else {
    key = frame.time;
    if (OnOldTimeLine(cam, frame)) return false;
    if (last_emitted_key_ && frame.time <= *last_emitted_key_ + options_.tolerance) {
      ++cam.late;
      ++counters_.late_frames;
      return false;
    }
    TimeNs best = std::numeric_limits<TimeNs>::max();
    for (OpenSet& o : open_) {
      const TimeNs distance = std::llabs(o.set.key - frame.time);
      if (distance <= options_.tolerance && !o.set.Has(c) && distance < best) {
        best = distance;
        target = &o;
      }
    }
    cam.last_key = cam.last_key ? std::max(*cam.last_key, frame.time) : frame.time;
  }
  if (!first_key_) first_key_ = key;
  if (target == nullptr) {
    OpenSet open;
    open.opened = now;
    open.set.key = key;
    open.set.time = frame.time;
    open.set.earliest_arrival = frame.arrival;
    open.set.frames.resize(cameras_.size());
    Insert(std::move(open));
    for (OpenSet& o : open_) {
      if (o.set.key == key && o.set.cameras == 0) target = &o;
    }
  }
  FrameSet& set = target->set;
  if (set.cameras == 0 || frame.time < set.time) set.time = frame.time;
  if (set.cameras == 0 || frame.arrival < set.earliest_arrival)
    set.earliest_arrival = frame.arrival;
  set.cameras |= CameraBit(c);
  set.frames[c] = std::move(frame);
  ++cam.pending;
  ++counters_.frames;
  return true;
}

bool Synchronizer::OnOldTimeLine(CameraSync& cam, const Frame& frame) {
  if (options_.clock_step == 0) return false;
  if (!cam.clock_went_back) {
    if (!cam.last_key || frame.time >= *cam.last_key - options_.clock_step) return false;
    cam.clock_went_back = true;
  }
  for (const CameraSync& other : cameras_) {
    if (other.active && !other.clock_went_back) {
      ++counters_.step_dropped_frames;
      return true;
    }
  }
  // Every active camera is on the new time line: every open set is on the
  // old one.
  for (const OpenSet& open : open_) {
    for (int c = 0; c < num_cameras(); ++c) {
      if (!open.set.Has(c)) continue;
      --cameras_[c].pending;
      ++counters_.step_dropped_frames;
    }
  }
  open_.clear();
  for (CameraSync& c : cameras_) {
    c.last_key.reset();
    c.clock_went_back = false;
  }
  last_emitted_key_.reset();
  ++counters_.clock_steps;
  return false;
}

bool Synchronizer::Ready(const OpenSet& open, TimeNs now, bool* by_deadline) const {
  *by_deadline = false;
  bool waiting = false;
  for (int c = 0; c < num_cameras(); ++c) {
    const CameraSync& cam = cameras_[c];
    if (!cam.active || open.set.Has(c)) continue;
    const std::int64_t horizon =
        open.set.key + (options_.mode == SyncMode::kTimestamp ? options_.tolerance : 0);
    if (cam.last_key && *cam.last_key > horizon) continue;  // it has moved past this set
    waiting = true;
    break;
  }
  if (!waiting) return true;
  if (now - open.opened >= options_.max_wait) {
    *by_deadline = true;
    return true;
  }
  return false;
}

bool Synchronizer::Overflowing(const OpenSet& oldest) const {
  if (static_cast<int>(open_.size()) > num_cameras() * options_.max_open_sets) return true;
  for (int c = 0; c < num_cameras(); ++c) {
    if (oldest.set.Has(c) && cameras_[c].pending > options_.max_open_sets) return true;
  }
  return false;
}

FrameSet Synchronizer::Emit(OpenSet open) {
  FrameSet set = std::move(open.set);
  for (int c = 0; c < num_cameras(); ++c) {
    if (set.Has(c)) {
      --cameras_[c].pending;
    } else {
      ++cameras_[c].missing;
    }
  }
  bool complete = true;
  for (int c = 0; c < num_cameras(); ++c) {
    if (cameras_[c].active && !set.Has(c)) complete = false;
  }
  ++(complete ? counters_.complete : counters_.partial);
  ++counters_.sets;
  set.index = options_.mode == SyncMode::kFrameId ? set.key - *first_key_ : next_index_;
  ++next_index_;
  last_emitted_key_ = set.key;
  if (options_.align_frame_ids) {
    emitted_.push_back({set.key, set.earliest_arrival});
    if (emitted_.size() > 64) emitted_.pop_front();
  }
  return set;
}

std::vector<FrameSet> Synchronizer::Poll(TimeNs now) {
  std::vector<FrameSet> out;
  // Overflow: the oldest set goes while a camera it holds has more than
  // max_open_sets frames waiting (the cameras missing from it are that far
  // behind), or while more sets are open than all cameras' windows together
  // (a memory bound). Never merely because sets are open: a camera that runs
  // ahead opens sets of its own, and forcing the oldest out for those would
  // drop the frames the healthy cameras are still delivering (issue #8).
  while (!open_.empty() && Overflowing(open_.front())) {
    ++counters_.overflow_sets;
    out.push_back(Emit(std::move(open_.front())));
    open_.pop_front();
  }
  int last_ready = -1;
  bool deadline_of_last = false;
  for (int i = 0; i < static_cast<int>(open_.size()); ++i) {
    bool by_deadline = false;
    if (Ready(open_[i], now, &by_deadline)) {
      last_ready = i;
      deadline_of_last = by_deadline;
    }
  }
  for (int i = 0; i <= last_ready; ++i) {
    if (i == last_ready && deadline_of_last) ++counters_.deadline_sets;
    out.push_back(Emit(std::move(open_.front())));
    open_.pop_front();
  }
  return out;
}

std::vector<FrameSet> Synchronizer::Flush() {
  std::vector<FrameSet> out;
  while (!open_.empty()) {
    out.push_back(Emit(std::move(open_.front())));
    open_.pop_front();
  }
  return out;
}

std::optional<TimeNs> Synchronizer::NextDeadline() const {
  std::optional<TimeNs> deadline;
  for (const OpenSet& o : open_) {
    const TimeNs d = o.opened + options_.max_wait;
    if (!deadline || d < *deadline) deadline = d;
  }
  return deadline;
}

}  // namespace skywatch
