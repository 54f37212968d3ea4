#include "engine/localization/frame_candidates.h"

#include <cmath>
#include <map>
#include <sstream>

#include "engine/core/error.h"

namespace skywatch {
namespace {

void Add(const Observation2d& row, const Rig& rig, const std::string& source,
         FrameCandidates* set) {
  const int c = rig.IndexOf(row.camera);
  if (c < 0) throw InputError(source + ": unknown camera '" + row.camera + "'");
  set->pixels[c].emplace_back(row.x, row.y);
  set->rows[c].push_back(row);
}

}  // namespace

FrameCandidates MakeFrameCandidates(FrameIndex frame, TimeNs time, const Rig& rig,
                                    const std::vector<Observation2d>& rows,
                                    const std::string& source) {
  FrameCandidates set;
  set.frame = frame;
  set.time = time;
  set.pixels.assign(rig.cameras.size(), {});
  set.rows.assign(rig.cameras.size(), {});
  for (const Observation2d& row : rows) Add(row, rig, source, &set);
  return set;
}

std::vector<FrameCandidates> GroupByFrame(const std::vector<Observation2d>& rows, const Rig& rig,
                                          const std::string& source) {
  std::map<FrameIndex, FrameCandidates> frames;
  std::map<FrameIndex, double> first_t;
  for (const Observation2d& row : rows) {
    auto [it, inserted] = frames.try_emplace(row.frame);
    FrameCandidates& set = it->second;
    if (inserted) {
      set = MakeFrameCandidates(row.frame, SecondsToNs(row.t), rig, {}, source);
      first_t[row.frame] = row.t;
    } else if (std::abs(first_t[row.frame] - row.t) > 1e-3) {
      std::ostringstream msg;
      msg << source << ": frame " << row.frame << " has rows with different t ("
          << first_t[row.frame] << " and " << row.t << ")";
      throw InputError(msg.str());
    }
    Add(row, rig, source, &set);
  }
  std::vector<FrameCandidates> out;
  out.reserve(frames.size());
  for (auto& [frame, set] : frames) out.push_back(std::move(set));
  return out;
}

}  // namespace skywatch
