#pragma once
// gt.csv and tracks.csv rows as the per-frame input of the MOT metrics: one
// MotFrame per ground-truth frame (uav ids numbered in order of appearance),
// with the track rows of that frame as hypotheses; track rows of frames
// without ground truth are ignored.
#include <vector>

#include "engine/core/observation.h"
#include "tests/metrics/mot_metrics.h"

namespace skywatch::metrics {

std::vector<MotFrame> FramesFromRows(const std::vector<GtRow>& truth,
                                     const std::vector<TrackRow>& tracks);

}  // namespace skywatch::metrics
