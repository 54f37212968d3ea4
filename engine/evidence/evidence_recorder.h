#pragma once
// The evidence of alerts (issue 25, docs/evidence.md): a FrameRing per
// camera fed with every frame (the pipeline's before-detect hook, or the
// demo's renders), the tracks' boxes from the CandidateUpdates on the bus,
// and on every Alert on the bus a capture of the alert's track: once the
// post-roll is buffered, per camera that saw the track a snapshot with the
// target boxed, a crop and a clip, published as one events::Evidence on the
// same bus. Encoding runs on the recorder's own thread; the bus handlers and
// AddFrame only copy. The engine makes the bytes; storing them is the
// server's (no files, no SQL here).
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/core/stoppable_thread.h"
#include "engine/events/events.h"
#include "engine/evidence/frame_ring.h"
#include "engine/evidence/track_boxes.h"

namespace skywatch::evidence {

struct EvidenceOptions {
  FrameRingOptions ring;
  double pre_s = 5;          // clip from alert - pre_s ...
  double post_s = 5;         // ... to alert + post_s (ring.seconds >= pre_s + post_s)
  double cooldown_s = 60;    // further alerts of a track this soon add no capture
  int clip_max_side = 640;   // clips are scaled down to this (snapshots and crops are not)
  int jpeg_quality = 85;     // 1..100
  double min_box_px = 24;    // a candidate without a box is drawn this big (raw pixels)
  double crop_margin = 1.0;  // crop: the box grown by this x its size on each side
  int min_crop_px = 64;      // ... at least this square (ring pixels)
  double box_max_dt = 0.25;  // a frame's box: the track's nearest box within this (s)
  double max_wait_s = 20;    // wall seconds to wait for the post-roll, then capture what is there
  std::string temp_dir;      // the clip encoder's temporary files ("" = system temp)
  void Check() const;        // std::invalid_argument naming the field
};

struct EvidenceStats {
  std::int64_t captures = 0;            // Evidence events published
  std::int64_t skipped = 0;             // alerts inside a track's cooldown
  std::int64_t failed = 0;              // captures that threw (logged)
  std::vector<std::size_t> ring_bytes;  // per camera
  std::vector<std::size_t> ring_frames;
};

class EvidenceRecorder {
 public:
  EvidenceRecorder(events::EventBus& bus, std::vector<CameraId> cameras, EvidenceOptions options);
  ~EvidenceRecorder();
  EvidenceRecorder(const EvidenceRecorder&) = delete;
  EvidenceRecorder& operator=(const EvidenceRecorder&) = delete;

  // Camera `camera` (index in `cameras`) saw `image` at rig time t. A
  // downscaled image says the raw size (the boxes' pixels) in source_*; 0:
  // the image's own. Copies the pixels when the ring keeps the frame.
  void AddFrame(int camera, double t, std::int64_t frame_id, const cv::Mat& image,
                int source_width = 0, int source_height = 0);
  EvidenceStats Stats() const;

 private:
  struct Pending {
    events::Alert alert;
    std::chrono::steady_clock::time_point queued;
  };
  void OnEvent(const events::Event& event);
  void Run(const StopSignal& stop);
  bool Due(const Pending& p) const;
  events::Evidence Capture(const events::Alert& alert) const;

  events::EventBus& bus_;
  std::vector<CameraId> cameras_;
  EvidenceOptions options_;
  std::vector<std::unique_ptr<FrameRing>> rings_;
  std::vector<std::atomic<double>> scale_;  // ring pixels per raw pixel, per camera
  TrackBoxes boxes_;
  mutable std::mutex mutex_;
  std::deque<Pending> pending_;
  std::map<TrackId, double> last_capture_t_;  // alert time of the track's last capture
  std::atomic<std::int64_t> captures_{0}, skipped_{0}, failed_{0};
  events::ScopedSubscription subscription_;
  StoppableThread thread_;  // last: stops first
};

}  // namespace skywatch::evidence
