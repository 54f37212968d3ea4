#include "engine/evidence/track_boxes.h"

#include <algorithm>
#include <cmath>

namespace skywatch::evidence {

TrackBoxes::TrackBoxes(std::vector<CameraId> cameras, double keep_s, double min_box_px)
    : cameras_(std::move(cameras)), keep_s_(keep_s), min_box_px_(min_box_px) {}

void TrackBoxes::Add(const events::CandidateUpdate& update) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const events::CameraCandidates& camera : update.cameras) {
    const auto it = std::find(cameras_.begin(), cameras_.end(), camera.camera);
    if (it == cameras_.end()) continue;
    const int index = static_cast<int>(it - cameras_.begin());
    for (const events::CandidateView& c : camera.candidates) {
      if (c.track_id < 0) continue;
      const double w = std::max(c.w, min_box_px_);
      const double h = std::max(c.h, min_box_px_);
      boxes_.push_back({update.t, index, c.track_id, cv::Rect2d(c.x - w / 2, c.y - h / 2, w, h)});
    }
  }
  while (!boxes_.empty() && boxes_.front().t < update.t - keep_s_) boxes_.pop_front();
}

std::optional<cv::Rect2d> TrackBoxes::Nearest(int camera, TrackId track, double t,
                                              double max_dt) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<cv::Rect2d> best;
  double best_dt = max_dt;
  for (const SeenBox& b : boxes_) {
    if (b.camera != camera || b.track_id != track) continue;
    const double dt = std::abs(b.t - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = b.box;
    }
  }
  return best;
}

}  // namespace skywatch::evidence
