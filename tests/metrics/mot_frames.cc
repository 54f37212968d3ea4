#include "tests/metrics/mot_frames.h"

#include <map>
#include <string>

namespace skywatch::metrics {

std::vector<MotFrame> FramesFromRows(const std::vector<GtRow>& truth,
                                     const std::vector<TrackRow>& tracks) {
  std::map<FrameIndex, MotFrame> frames;
  std::map<std::string, std::int64_t> ids;
  for (const GtRow& g : truth) {
    const auto id = ids.emplace(g.uav_id, static_cast<std::int64_t>(ids.size())).first->second;
    frames[g.frame].truth.push_back({id, Eigen::Vector3d(g.x, g.y, g.z)});
  }
  for (const TrackRow& t : tracks) {
    const auto it = frames.find(t.frame);
    if (it != frames.end())
      it->second.hypotheses.push_back({t.track_id, Eigen::Vector3d(t.x, t.y, t.z)});
  }
  std::vector<MotFrame> out;
  out.reserve(frames.size());
  for (auto& [frame, f] : frames) out.push_back(std::move(f));
  return out;
}

}  // namespace skywatch::metrics
