#include "server/app/result_publisher.h"

#include <utility>

namespace skywatch::server {

std::vector<CameraId> RigCameraIds(const Rig& rig) {
  std::vector<CameraId> ids;
  for (const RigCamera& cam : rig.cameras) ids.push_back(cam.id);
  return ids;
}

ResultPublisher::ResultPublisher(events::EventBus& bus, std::vector<CameraId> camera_ids,
                                 double candidates_rate_hz)
    : bus_(bus), camera_ids_(std::move(camera_ids)), limiter_(1, candidates_rate_hz) {}

ResultPublisher::ResultPublisher(events::EventBus& bus, const Rig& rig, double candidates_rate_hz)
    : ResultPublisher(bus, RigCameraIds(rig), candidates_rate_hz) {}

void ResultPublisher::PublishCandidates(const SurveillanceResult& r) {
  if (limiter_.Due(0)) bus_.Publish(display::ToCandidateUpdate(r, camera_ids_));
}

void ResultPublisher::operator()(SurveillanceResult& r) {
  PublishCandidates(r);
  last_t_ = r.update.t;
  bus_.Publish(std::move(r.update));
}

}  // namespace skywatch::server
