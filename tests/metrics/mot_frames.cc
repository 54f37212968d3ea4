#include "tests/metrics/mot_frames.h"

#include <fstream>
#include <map>
#include <stdexcept>

#include "engine/core/csv_reader.h"
#include "engine/core/error.h"

namespace skywatch::metrics {

std::vector<DistractorRow> ReadDistractors(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  CsvReader csv(in, path);
  csv.ReadHeader({"frame", "x", "y", "z"});
  std::vector<DistractorRow> rows;
  while (csv.Next())
    rows.push_back({csv.Integer("frame", 0),
                    Eigen::Vector3d(csv.Finite("x"), csv.Finite("y"), csv.Finite("z"))});
  return rows;
}

std::vector<MotFrame> FramesFromRows(const std::vector<GtRow>& truth,
                                     const std::vector<TrackRow>& tracks,
                                     const std::vector<DistractorRow>& distractors) {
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
  for (const DistractorRow& d : distractors) {
    const auto it = frames.find(d.frame);
    if (it != frames.end()) it->second.dont_care.push_back({0, d.position});
  }
  std::vector<MotFrame> out;
  out.reserve(frames.size());
  for (auto& [frame, f] : frames) out.push_back(std::move(f));
  return out;
}

}  // namespace skywatch::metrics
