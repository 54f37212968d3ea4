#pragma once
// Groups the frames of all cameras into frame sets, either by frame id
// (hardware trigger: every camera stamps the same trigger count) or by
// capture timestamp within a tolerance. Pure logic, no threads: the caller
// passes the host time `now`, which makes it deterministic to test.
//
// A set leaves (Poll) as soon as one of these holds:
//  - it holds a frame of every active camera (complete);
//  - every active camera that is missing has already delivered a later frame
//    (frames of one camera arrive in order, so it will never come);
//  - its deadline passed: max_wait after its first frame arrived (a late or
//    dead camera never stalls the others);
//  - overflow: a camera it holds has more than max_open_sets frames
//    waiting, or more than num_cameras * max_open_sets sets are open. A
//    camera that runs ahead only fills its own window (CanAccept turns
//    false), it never pushes out a set the others are still filling.
// Sets leave in key order; a set that is ready forces out every earlier one.
// A frame whose set has already left is late: dropped and counted.
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "engine/capture/frame.h"

namespace skywatch {

enum class SyncMode { kFrameId, kTimestamp };

struct SynchronizerOptions {
  SyncMode mode = SyncMode::kTimestamp;
  // kTimestamp: a frame joins an open set whose reference time (its first
  // frame's) is within this. It must cover the largest spread between two
  // cameras' stamps of one instant and stay below half the frame period.
  TimeNs tolerance = 5'000'000;
  // kFrameId: ids count modulo this (65536 for 16-bit GigE Vision block
  // ids); 0 = they never wrap. Keys are unwrapped to 64 bits.
  std::int64_t frame_id_wrap = 0;
  bool frame_id_skips_zero = false;  // GigE Vision: block id 0 is never used (65535 -> 1)
  // kFrameId, live cameras: a camera's ids count from its own acquisition
  // start, so a camera that started after the trigger did, or re-opened
  // after a fault, is offset from the others. With this on, a camera's first
  // frame (at the start and after it was inactive) takes the key of the set
  // whose earliest arrival (host time) is within `align_window` of its own
  // arrival, or else the next key after the largest so far (it is the first
  // of a new trigger), and its later ids keep that offset. `align_window`
  // must be below half the trigger period and above the spread of one
  // trigger's arrivals. Off for recorded videos (arrival means nothing).
  bool align_frame_ids = false;
  TimeNs align_window = 10'000'000;
  TimeNs max_wait = 100'000'000;  // host time a set waits for late cameras
  // kTimestamp: a camera whose frame is stamped more than this before its
  // previous one had its clock stepped back. Once every active camera has
  // (the host clock of host timestamps stepped back: all within a frame or
  // two), the frame sets start a new time line there: the open sets, all on
  // the old one, are dropped, and so are the frames of the cameras that
  // stepped first, while they wait for the others. Without it every frame
  // would be late until the clock caught up (a 1 h step: 1 h without sets).
  // A camera that steps alone (its own clock restarted) only loses its own
  // frames, as late ones, as before. 0: off. Must exceed the tolerance.
  TimeNs clock_step = 2'000'000'000;
  int max_open_sets = 8;  // frames one camera may have waiting in open sets
  void Check() const;     // throws std::invalid_argument naming the field
};

struct SyncCounters {
  std::int64_t frames = 0;    // accepted
  std::int64_t sets = 0;      // emitted
  std::int64_t complete = 0;  // with every camera active at emission
  std::int64_t partial = 0;
  std::int64_t late_frames = 0;  // their set had already left
  std::int64_t duplicate_frames = 0;
  std::int64_t overflow_sets = 0;        // forced out by max_open_sets
  std::int64_t deadline_sets = 0;        // forced out by max_wait
  std::int64_t clock_steps = 0;          // new time lines started (clock_step)
  std::int64_t step_dropped_frames = 0;  // frames of the old time line dropped at a step
};

class Synchronizer {
 public:
  Synchronizer(int num_cameras, SynchronizerOptions options = {});

  // Inactive (down) cameras are not waited for. All start active.
  void SetActive(int camera, bool active);
  bool active(int camera) const { return cameras_.at(camera).active; }
  // False while `camera` already has max_open_sets frames waiting in open
  // sets: the caller should leave its next frame queued (back-pressure).
  bool CanAccept(int camera) const;

  // `frame.camera` must be in [0, num_cameras). Returns false if the frame
  // was dropped (late or duplicate).
  bool Add(Frame frame, TimeNs now);
  // Sets ready at host time `now`, in key order.
  std::vector<FrameSet> Poll(TimeNs now);
  // Every open set, partial or not (end of stream, shutdown).
  std::vector<FrameSet> Flush();
  // Earliest deadline among open sets (when Poll may have something new).
  std::optional<TimeNs> NextDeadline() const;
  int open_sets() const { return static_cast<int>(open_.size()); }
  int num_cameras() const { return static_cast<int>(cameras_.size()); }

  const SyncCounters& counters() const { return counters_; }
  std::int64_t late_frames(int camera) const { return cameras_.at(camera).late; }
  // Emitted sets that do not hold `camera` (its lost frames, as seen downstream).
  std::int64_t missing(int camera) const { return cameras_.at(camera).missing; }

  // kFrameId: the 64-bit key of a raw id of a camera whose ids are `offset`
  // behind the keys (exposed for tests).
  std::int64_t UnwrapFrameId(std::int64_t raw_id, std::int64_t offset = 0);
  // kFrameId with align_frame_ids: camera c's current id offset.
  std::int64_t frame_id_offset(int camera) const { return cameras_.at(camera).offset; }

 private:
  struct CameraSync {
    bool active = true;
    std::optional<std::int64_t> last_key;  // kFrameId: key; kTimestamp: capture time
    int pending = 0;                       // frames waiting in open sets
    std::int64_t late = 0;
    std::int64_t missing = 0;
    std::int64_t offset = 0;       // key = unwrapped id + offset (align_frame_ids)
    bool align = true;             // the next frame (re)learns the offset
    bool clock_went_back = false;  // clock_step: waiting for the others to step
  };
  struct Emitted {
    std::int64_t key;
    TimeNs earliest_arrival;
  };
  struct OpenSet {
    FrameSet set;
    TimeNs opened = 0;
  };

  bool Ready(const OpenSet& open, TimeNs now, bool* by_deadline) const;
  // kTimestamp, clock_step: true (and the frame is dropped) if `frame`'s
  // camera has stepped back but not every active camera has yet; the last
  // one to step starts the new time line (and its frame is kept).
  bool OnOldTimeLine(CameraSync& cam, const Frame& frame);
  std::int64_t AlignedOffset(const Frame& frame) const;
  std::int64_t IdResidue(std::int64_t raw_id) const;
  bool Overflowing(const OpenSet& oldest) const;
  FrameSet Emit(OpenSet open);
  void Insert(OpenSet open);

  SynchronizerOptions options_;
  std::vector<CameraSync> cameras_;
  std::deque<OpenSet> open_;     // sorted by key
  std::deque<Emitted> emitted_;  // the last sets out (align_frame_ids)
  std::optional<std::int64_t> last_emitted_key_;
  std::optional<std::int64_t> first_key_;
  std::optional<std::int64_t> reference_key_;  // largest unwrapped id so far
  FrameIndex next_index_ = 0;
  SyncCounters counters_;
};

}  // namespace skywatch
