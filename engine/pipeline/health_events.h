#pragma once
// The pipeline's statistics as the engine's typed health event
// (engine/events/events.h), for the server and the store: one line to
// publish, e.g. every second:
//   bus.Publish(ToHealthUpdate(pipeline.Stats(), t, camera_ids));
#include <string>
#include <utility>
#include <vector>

#include "engine/core/types.h"
#include "engine/events/events.h"
#include "engine/pipeline/stats.h"

namespace skywatch {

// `camera_ids[c]` names camera c (the rig's ids); cameras without an id keep
// the source's description. `t` is the rig clock in seconds.
inline events::HealthUpdate ToHealthUpdate(const PipelineStats& stats, double t,
                                           const std::vector<CameraId>& camera_ids = {}) {
  events::HealthUpdate update;
  update.t = t;
  update.fps = stats.frame_sets_per_s;
  for (size_t c = 0; c < stats.cameras.size(); ++c) {
    const CameraHealthStats& in = stats.cameras[c];
    events::CameraHealth out;
    out.id = c < camera_ids.size() ? camera_ids[c] : in.name;
    out.state = CameraStateName(in.state);
    out.fps = in.fps;
    out.drops = in.drops + in.late + in.source_errors;
    out.last_frame_age_s = in.last_frame_age_s;
    update.cameras.push_back(std::move(out));
  }
  for (const StageStats& s : stats.stages) {
    update.stages.push_back({s.name, s.timing.mean_ms, s.timing.p99_ms});
  }
  update.stages.push_back({"latency", stats.latency.mean_ms, stats.latency.p99_ms});
  return update;
}

}  // namespace skywatch
