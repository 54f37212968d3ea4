#include "engine/display/candidate_views.h"

#include <cmath>
#include <map>

namespace skywatch::display {

events::CandidateUpdate ToCandidateUpdate(const SurveillanceResult& result,
                                          const std::vector<CameraId>& camera_ids) {
  events::CandidateUpdate update;
  update.t = NsToSeconds(result.time);
  update.frame = result.frame;
  std::map<CameraId, int> index;
  for (const CameraId& id : camera_ids) {
    index.emplace(id, static_cast<int>(update.cameras.size()));
    update.cameras.push_back({id, {}});
  }
  for (const Observation2d& row : result.detections) {
    const auto it = index.find(row.camera);
    if (it == index.end()) continue;
    events::CandidateView v;
    v.x = row.x;
    v.y = row.y;
    v.w = std::isfinite(row.w) ? row.w : 0;
    v.h = std::isfinite(row.h) ? row.h : 0;
    v.score = std::isfinite(row.score) ? row.score : 0;
    update.cameras[static_cast<std::size_t>(it->second)].candidates.push_back(v);
  }
  // Point -> track, then every view of every point (its candidate index
  // counts within the camera, in row order: MakeFrameCandidates keeps it).
  std::vector<TrackId> track_of_point(result.points.size(), -1);
  for (const TrackState& track : result.tracks) {
    if (track.id >= 0 && track.assigned_point >= 0 &&
        track.assigned_point < static_cast<int>(track_of_point.size()))
      track_of_point[static_cast<std::size_t>(track.assigned_point)] = track.id;
  }
  for (std::size_t p = 0; p < result.points.size(); ++p) {
    for (const ViewRef& view : result.points[p].views) {
      if (view.camera_index < 0 || view.camera_index >= static_cast<int>(update.cameras.size()))
        continue;
      auto& candidates = update.cameras[static_cast<std::size_t>(view.camera_index)].candidates;
      if (view.candidate_index < 0 || view.candidate_index >= static_cast<int>(candidates.size()))
        continue;
      auto& c = candidates[static_cast<std::size_t>(view.candidate_index)];
      c.point = static_cast<int>(p);
      c.track_id = track_of_point[p];
    }
  }
  return update;
}

}  // namespace skywatch::display
