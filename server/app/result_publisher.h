#pragma once
// The engines' result publisher (demo, configured site, MQTT fusion node):
// the application's, not the display's (which only makes the candidate views).
#include <atomic>
#include <vector>

#include "engine/display/camera_images.h"
#include "engine/display/candidate_views.h"
#include "engine/events/events.h"
#include "engine/pipeline/surveillance_pipeline.h"

namespace skywatch::server {

// The rig's camera ids, in rig order (what the engines' publishers and
// evidence recorders are keyed by).
std::vector<CameraId> RigCameraIds(const Rig& rig);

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
  display::RateLimiter limiter_;
  std::atomic<double> last_t_{0};
};

}  // namespace skywatch::server
