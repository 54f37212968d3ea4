#include "engine/evidence/evidence_recorder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "engine/core/log_line.h"
#include "engine/evidence/evidence_media.h"

namespace skywatch::evidence {
namespace {

cv::Rect2d Scaled(const cv::Rect2d& box, double s) {
  return {box.x * s, box.y * s, box.width * s, box.height * s};
}

std::shared_ptr<const std::string> Shared(std::string bytes) {
  return std::make_shared<const std::string>(std::move(bytes));
}

}  // namespace

void EvidenceOptions::Check() const {
  ring.Check();
  if (!(pre_s >= 0) || !(post_s >= 0))
    throw std::invalid_argument("evidence: pre_s/post_s must be >= 0");
  if (pre_s + post_s > ring.seconds)
    throw std::invalid_argument("evidence: pre_s + post_s must be <= ring seconds");
  if (!(cooldown_s >= 0)) throw std::invalid_argument("evidence: cooldown_s must be >= 0");
  if (clip_max_side < 16) throw std::invalid_argument("evidence: clip_max_side must be >= 16");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw std::invalid_argument("evidence: jpeg_quality must be in [1, 100]");
  if (!(min_box_px > 0) || !(crop_margin >= 0) || min_crop_px < 1 || !(box_max_dt > 0) ||
      !(max_wait_s > 0))
    throw std::invalid_argument(
        "evidence: min_box_px, box_max_dt, max_wait_s must be > 0, crop_margin >= 0, "
        "min_crop_px >= 1");
}

EvidenceRecorder::EvidenceRecorder(events::EventBus& bus, std::vector<CameraId> cameras,
                                   EvidenceOptions options)
    : bus_(bus),
      cameras_(std::move(cameras)),
      options_((options.Check(), options)),
      scale_(cameras_.size()),
      boxes_(cameras_, options_.ring.seconds, options_.min_box_px),
      subscription_(bus_, [this](const events::Event& e) { OnEvent(e); }) {
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    rings_.push_back(std::make_unique<FrameRing>(options_.ring));
    scale_[c] = 1.0;
  }
  thread_.Start([this](const StopSignal& stop) { Run(stop); });
}

EvidenceRecorder::~EvidenceRecorder() { thread_.Stop(); }

void EvidenceRecorder::AddFrame(int camera, double t, std::int64_t frame_id, const cv::Mat& image,
                                int source_width, int source_height) {
  if (camera < 0 || camera >= static_cast<int>(rings_.size()) || image.empty()) return;
  (void)source_height;
  scale_[static_cast<std::size_t>(camera)] =
      source_width > 0 ? static_cast<double>(image.cols) / source_width : 1.0;
  rings_[static_cast<std::size_t>(camera)]->Push(t, frame_id, image);
}

EvidenceStats EvidenceRecorder::Stats() const {
  EvidenceStats s;
  s.captures = captures_;
  s.skipped = skipped_;
  s.failed = failed_;
  for (const auto& ring : rings_) {
    s.ring_bytes.push_back(ring->bytes());
    s.ring_frames.push_back(ring->size());
  }
  return s;
}

void EvidenceRecorder::OnEvent(const events::Event& event) {
  if (const auto* update = std::get_if<events::CandidateUpdate>(&event)) {
    boxes_.Add(*update);
  } else if (const auto* alert = std::get_if<events::Alert>(&event)) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto last = last_capture_t_.find(alert->track_id);
    if (last != last_capture_t_.end() && alert->t - last->second < options_.cooldown_s) {
      ++skipped_;
      return;
    }
    last_capture_t_[alert->track_id] = alert->t;
    pending_.push_back({*alert, std::chrono::steady_clock::now()});
  }
}

bool EvidenceRecorder::Due(const Pending& p) const {
  double newest = -std::numeric_limits<double>::infinity();
  for (const auto& ring : rings_) newest = std::max(newest, ring->newest_t());
  return newest >= p.alert.t + options_.post_s ||
         std::chrono::steady_clock::now() - p.queued >
             std::chrono::duration<double>(options_.max_wait_s);
}

void EvidenceRecorder::Run(const StopSignal& stop) {
  while (!stop.WaitFor(std::chrono::milliseconds(100))) {
    for (;;) {
      std::optional<events::Alert> alert;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!pending_.empty() && Due(pending_.front())) {
          alert = pending_.front().alert;
          pending_.pop_front();
        }
      }
      if (!alert) break;
      try {
        bus_.Publish(Capture(*alert));
        ++captures_;
      } catch (const std::exception& e) {
        ++failed_;
        LogLine("skywatch: evidence of alert ", alert->id, " (track ", alert->track_id,
                "): ", e.what());
      }
      if (stop.stopped()) return;
    }
  }
}

events::Evidence EvidenceRecorder::Capture(const events::Alert& alert) const {
  events::Evidence evidence;
  evidence.t = alert.t;
  evidence.track_id = alert.track_id;
  evidence.alert_id = alert.id;
  evidence.alert_kind = alert.kind;
  evidence.zone = alert.zone;
  for (std::size_t c = 0; c < rings_.size(); ++c) {
    const std::vector<RingFrame> frames =
        rings_[c]->Between(alert.t - options_.pre_s, alert.t + options_.post_s);
    const double scale = scale_[c];
    // Each frame's box of the track (ring pixels); the snapshot is the boxed
    // frame nearest the alert.
    std::vector<std::optional<cv::Rect2d>> boxes;
    int best = -1;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      auto box =
          boxes_.Nearest(static_cast<int>(c), alert.track_id, frames[i].t, options_.box_max_dt);
      if (box) box = Scaled(*box, scale);
      boxes.push_back(box);
      if (box && (best < 0 || std::abs(frames[i].t - alert.t) <
                                  std::abs(frames[static_cast<std::size_t>(best)].t - alert.t)))
        best = static_cast<int>(i);
    }
    if (best < 0) continue;  // this camera did not see the track
    const RingFrame& shot = frames[static_cast<std::size_t>(best)];
    const cv::Rect2d box = *boxes[static_cast<std::size_t>(best)];

    events::EvidenceMedia snapshot;
    snapshot.camera = cameras_[c];
    snapshot.kind = "snapshot";
    snapshot.content_type = "image/jpeg";
    snapshot.extension = "jpg";
    snapshot.t = shot.t;
    snapshot.width = shot.image.cols;
    snapshot.height = shot.image.rows;
    snapshot.box = {box.x, box.y, box.width, box.height};
    snapshot.bytes = Shared(EncodeJpeg(DrawBox(shot.image, box), options_.jpeg_quality));
    evidence.media.push_back(snapshot);

    const cv::Rect crop_rect =
        CropRect(box, shot.image.size(), options_.crop_margin, options_.min_crop_px);
    if (!crop_rect.empty()) {
      events::EvidenceMedia crop = snapshot;
      crop.kind = "crop";
      crop.width = crop_rect.width;
      crop.height = crop_rect.height;
      crop.box = {box.x - crop_rect.x, box.y - crop_rect.y, box.width, box.height};
      crop.bytes = Shared(EncodeJpeg(shot.image(crop_rect), options_.jpeg_quality));
      evidence.media.push_back(crop);
    }

    // The clip: every buffered frame of the window, scaled, boxed where the
    // track was seen; even sizes (VP8 wants them).
    const double s = FitScale(shot.image.size(), options_.clip_max_side);
    const cv::Size size(std::max(2, static_cast<int>(std::lround(shot.image.cols * s)) / 2 * 2),
                        std::max(2, static_cast<int>(std::lround(shot.image.rows * s)) / 2 * 2));
    std::vector<cv::Mat> clip;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      cv::Mat small;
      cv::resize(frames[i].image, small, size, 0, 0, cv::INTER_AREA);
      if (boxes[i]) {
        small = DrawBox(small,
                        Scaled(*boxes[i], static_cast<double>(size.width) / frames[i].image.cols));
      } else if (small.channels() == 1) {
        cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
      }
      clip.push_back(std::move(small));
    }
    const double span = frames.back().t - frames.front().t;
    const double fps = frames.size() > 1 ? std::clamp((frames.size() - 1) / span, 1.0, 60.0) : 1.0;
    events::EvidenceMedia video;
    video.camera = cameras_[c];
    video.kind = "clip";
    video.content_type = "video/webm";
    video.extension = "webm";
    video.t = frames.front().t;
    video.duration_s = static_cast<double>(frames.size()) / fps;
    video.frames = static_cast<int>(frames.size());
    video.width = size.width;
    video.height = size.height;
    video.box = {box.x * size.width / shot.image.cols, box.y * size.width / shot.image.cols,
                 box.width * size.width / shot.image.cols,
                 box.height * size.width / shot.image.cols};
    video.bytes = Shared(EncodeWebmClip(clip, fps, options_.temp_dir));
    evidence.media.push_back(video);
  }
  return evidence;
}

}  // namespace skywatch::evidence
