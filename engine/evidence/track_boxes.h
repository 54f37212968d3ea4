#pragma once
// Where each track was seen in each camera over the last seconds: the boxes
// of the candidates association gave a confirmed track (the CandidateUpdate
// the console draws), in the camera's raw pixels. The evidence recorder looks
// up the box nearest in time to a buffered frame. Thread-safe.
#include <deque>
#include <mutex>
#include <optional>

#include <opencv2/core.hpp>

#include "engine/events/events.h"

namespace skywatch::evidence {

struct SeenBox {
  double t = 0;
  int camera = 0;  // index in the recorder's camera list
  TrackId track_id = 0;
  cv::Rect2d box;  // raw pixels
};

class TrackBoxes {
 public:
  // `min_box_px`: a candidate without a box (or a smaller one) is drawn as a
  // square of this side around its centre; history older than `keep_s`
  // behind the newest update is dropped.
  TrackBoxes(std::vector<CameraId> cameras, double keep_s, double min_box_px);

  void Add(const events::CandidateUpdate& update);
  // The box of `track` in `camera` nearest to t, within max_dt seconds.
  std::optional<cv::Rect2d> Nearest(int camera, TrackId track, double t, double max_dt) const;

 private:
  std::vector<CameraId> cameras_;
  double keep_s_;
  double min_box_px_;
  mutable std::mutex mutex_;
  std::deque<SeenBox> boxes_;  // time order
};

}  // namespace skywatch::evidence
