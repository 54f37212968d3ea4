#include "tests/pipeline/track_video_score.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <vector>

#include "engine/io/csv_io.h"
#include "tests/metrics/mot_frames.h"

namespace skywatch::testing {

std::string TrackVideoDir(const std::string& name) {
  return std::string(SKYWATCH_TEST_TMP) + "/track_video_" + name;
}

TrackVideoScore ScoreTrackVideo(const std::string& name, bool distractors_dont_care,
                                double threshold_m) {
  return ScoreTrackDir(TrackVideoDir(name), distractors_dont_care, threshold_m);
}

TrackVideoScore ScoreTrackDir(const std::string& d, bool distractors_dont_care,
                              double threshold_m) {
  EXPECT_TRUE(std::filesystem::exists(d + "/tracks.csv"))
      << d << " is missing: run through ctest (a fixture of tests/pipeline renders it)";
  std::ifstream summary(d + "/track.txt");
  std::cout << summary.rdbuf();
  const auto truth = ReadGroundTruth(d + "/sim/gt.csv");
  const auto frames = metrics::FramesFromRows(
      truth, ReadTracks(d + "/tracks.csv"),
      distractors_dont_care ? metrics::ReadDistractors(d + "/sim/gt_distractors.csv")
                            : std::vector<metrics::DistractorRow>{});
  TrackVideoScore s;
  s.mot = metrics::ComputeClearMot(frames, threshold_m);
  s.identity = metrics::ComputeIdentityMetrics(frames, threshold_m);

  std::map<FrameIndex, std::vector<Eigen::Vector3d>> uavs;
  for (const auto& g : truth) uavs[g.frame].emplace_back(g.x, g.y, g.z);
  std::vector<double> errors;
  for (const auto& p : ReadPoints(d + "/points.csv")) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& u : uavs[p.frame])
      nearest = std::min(nearest, (u - Eigen::Vector3d(p.x, p.y, p.z)).norm());
    if (nearest < threshold_m) errors.push_back(nearest);
  }
  s.drone_points = static_cast<std::int64_t>(errors.size());
  s.point_rmse_m = metrics::Rmse(errors);

  std::map<FrameIndex, std::vector<Eigen::Vector3d>> points, tracks;
  for (const auto& p : ReadPoints(d + "/points.csv")) points[p.frame].emplace_back(p.x, p.y, p.z);
  for (const auto& t : ReadTracks(d + "/tracks.csv")) tracks[t.frame].emplace_back(t.x, t.y, t.z);
  auto nearest = [](const std::vector<Eigen::Vector3d>& xs, const Eigen::Vector3d& u) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : xs) best = std::min(best, (x - u).norm());
    return best;
  };
  std::vector<double> tracked_errors, point_errors;
  for (const auto& g : truth) {
    const Eigen::Vector3d u(g.x, g.y, g.z);
    const double p = nearest(points[g.frame], u), t = nearest(tracks[g.frame], u);
    if (p >= threshold_m || t >= threshold_m) continue;
    point_errors.push_back(p);
    tracked_errors.push_back(t);
  }
  s.frames_with_both = static_cast<std::int64_t>(tracked_errors.size());
  s.tracked_rmse_with_point_m = metrics::Rmse(tracked_errors);
  s.point_rmse_with_track_m = metrics::Rmse(point_errors);

  std::cout << std::filesystem::path(d).filename().string() << " from videos: MOTA " << s.mot.mota
            << " IDF1 " << s.identity.idf1 << " IDSW " << s.mot.id_switches << " FN "
            << s.mot.false_negatives << " FP " << s.mot.false_positives << " of " << s.mot.num_truth
            << ", RMSE " << s.mot.rmse_m << " m (points " << s.point_rmse_m << " m, "
            << s.drone_points << " on a UAV; on the " << s.frames_with_both
            << " UAV-frames with both: tracks " << s.tracked_rmse_with_point_m << " m, points "
            << s.point_rmse_with_track_m << " m)\n";
  return s;
}

}  // namespace skywatch::testing
