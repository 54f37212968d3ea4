#pragma once
// Scores the output of one render of the CTest fixtures of tests/pipeline
// (render_track_video.cmake: test-tmp/track_video_NAME with sim/gt.csv,
// tracks.csv, points.csv): CLEAR MOT and IDF1 of the tracks against gt.csv
// (the birds of gt_distractors.csv as "don't care" if asked), and the
// accuracy of the raw localised points, at the same match threshold.
#include <cstdint>
#include <string>

#include "tests/metrics/mot_metrics.h"

namespace skywatch::testing {

struct TrackVideoScore {
  metrics::ClearMotResult mot;
  metrics::IdentityResult identity;
  // Points of points.csv within the threshold of a UAV (their frame's
  // nearest), and their RMSE to it: what the tracker's output improves on.
  std::int64_t drone_points = 0;
  double point_rmse_m = 0.0;
  // On the UAV-frames that have both a track and a point within the
  // threshold (each the UAV's nearest): how far each is from the truth. The
  // fair comparison where tracks also cover frames without a point (coasting,
  // single-camera bearing updates), whose larger errors the point RMSE does
  // not contain.
  std::int64_t frames_with_both = 0;
  double tracked_rmse_with_point_m = 0.0;
  double point_rmse_with_track_m = 0.0;
};

// The fixture's output directory of render `name` (a preset or a scenario
// file's stem).
std::string TrackVideoDir(const std::string& name);

// Scores render `name`, prints track's summary (track.txt) and one line of
// scores. Expects (gtest) the files
// to exist.
TrackVideoScore ScoreTrackVideo(const std::string& name, bool distractors_dont_care,
                                double threshold_m = 1.0);
// The same for an output directory of that layout (sim/gt.csv, tracks.csv,
// points.csv, track.txt), e.g. one of tests/pipeline/near_collision.sh.
TrackVideoScore ScoreTrackDir(const std::string& dir, bool distractors_dont_care,
                              double threshold_m = 1.0);

}  // namespace skywatch::testing
