#pragma once
// Each camera's candidates of a frame set with what association made of
// them: the 3D point a candidate was triangulated into (LocalizedPoint::
// views) and the confirmed track that point was assigned to (TrackState::
// assigned_point). The console draws them on the camera images.
#include <atomic>
#include <vector>

#include "engine/display/camera_images.h"
#include "engine/events/events.h"
#include "engine/pipeline/surveillance_pipeline.h"

namespace skywatch::display {

// Every camera of `camera_ids` (rig order) with its candidates of `result`
// (in the order the detector gave them), each with point / track_id.
events::CandidateUpdate ToCandidateUpdate(const SurveillanceResult& result,
                                          const std::vector<CameraId>& camera_ids);

// The surveillance pipeline's sink side shared by serve's engines: publishes
// a CandidateUpdate at most rate_hz (the console needs no more; 0 = never)
// and the TrackUpdate of every set, and remembers the newest set's time.
class ResultPublisher {
 public:
  ResultPublisher(events::EventBus& bus, std::vector<CameraId> camera_ids,
                  double candidates_rate_hz = 10);
  ResultPublisher(events::EventBus& bus, const Rig& rig, double candidates_rate_hz = 10);
  // The pipeline's sink (moves r.update out).
  void operator()(SurveillanceResult& r);
  // Candidates only (a sink that publishes the tracks itself).
  void PublishCandidates(const SurveillanceResult& r);
  double last_t() const { return last_t_.load(); }

 private:
  events::EventBus& bus_;
  std::vector<CameraId> camera_ids_;
  RateLimiter limiter_;
  std::atomic<double> last_t_{0};
};

}  // namespace skywatch::display
