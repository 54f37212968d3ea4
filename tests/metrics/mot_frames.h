#pragma once
// gt.csv and tracks.csv rows as the per-frame input of the MOT metrics: one
// MotFrame per ground-truth frame (uav ids numbered in order of appearance),
// with the track rows of that frame as hypotheses and the distractors of
// that frame (gt_distractors.csv: birds) as "don't care"; track and
// distractor rows of frames without ground truth are ignored.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/core/observation.h"
#include "tests/metrics/mot_metrics.h"

namespace skywatch::metrics {

// One row of the simulator's gt_distractors.csv (frame,t,id,kind,x,y,z).
struct DistractorRow {
  FrameIndex frame = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// Reads gt_distractors.csv (needs the frame, x, y, z columns). Throws
// InputError (a std::runtime_error) naming the file and line on bad input.
std::vector<DistractorRow> ReadDistractors(const std::string& path);

std::vector<MotFrame> FramesFromRows(const std::vector<GtRow>& truth,
                                     const std::vector<TrackRow>& tracks,
                                     const std::vector<DistractorRow>& distractors = {});

}  // namespace skywatch::metrics
