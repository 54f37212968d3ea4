// `skywatch track --video` end to end: the simulator renders the swarm
// preset (five UAVs close together above four cameras) and the crossing
// preset (two UAVs crossing, three cameras, a bird and a static light), the
// full pipeline (ViBe detection per camera, association, localisation,
// tracking) runs on the videos, and tracks.csv is scored against gt.csv with
// CLEAR MOT and IDF1 (1 m threshold; the crossing's bird as "don't care", as
// tests/tracking does). Rendering and tracking happen once, in the CTest
// fixture track_video (render_track_video.cmake: each preset at its own
// length, swarm 10 s ~30-50 s, crossing 4 s ~15 s); the tests read its
// output. No option is given: the simulator's rig.json says its cameras are
// mono visible ("modality": "mono-visible"; before it did, the fixture
// passed `--modality mono-visible`), whose detector in the committed model
// is the per-pixel adaptive radius
// (docs/classification.md "Modalities"; docs/detection.md: swarm recall
// 0.72-0.79 per camera, 0.17-0.32 without; the fixed radius gives the swarm
// 0.29).
// Measured (seed 1, deterministic run to run; HEAD of session 6, and again
// with the rig's modality instead of the flag, the same bytes): swarm
// MOTA 0.968, IDF1 0.984 (24 misses of 750, 0 FP, 0 IDSW), crossing 0.956 /
// IDF1 0.978 (7 of 160, start-up only; the crossing preset's 10 seeds
// 0.95-0.9625, 0 IDSW, measured by hand). Issue 6's acceptance from video is
// asserted on both presets (and on the crossing scenarios,
// crossing_video_test.cc).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "engine/core/csv_reader.h"
#include "engine/io/csv_io.h"
#include "tests/pipeline/track_video_score.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

struct Score {
  metrics::ClearMotResult mot;
  metrics::IdentityResult idm;
  testing::TrackVideoScore full;
};

// The fixture's output directory of `preset` (render_track_video.cmake).
std::string Dir(const std::string& preset) { return testing::TrackVideoDir(preset); }

// Scores the fixture's tracks of `preset`; the distractors (birds) are
// "don't care" when `distractors_dont_care`.
Score ScorePreset(const std::string& preset, bool distractors_dont_care) {
  const testing::TrackVideoScore s = testing::ScoreTrackVideo(preset, distractors_dont_care);
  return {s.mot, s.identity, s};
}

metrics::ClearMotResult SwarmMot() { return ScorePreset("swarm", false).mot; }
Score Crossing() { return ScorePreset("crossing", true); }

std::vector<std::string> SwarmVideos() {
  std::vector<std::string> args;
  for (const char* cam : {"cam1", "cam2", "cam3", "cam4"}) {
    args.push_back("--video");
    args.push_back(std::string(cam) + "=" + Dir("swarm") + "/sim/" + cam + ".avi");
  }
  return args;
}

// Issue 8's acceptance: `simulate --preset swarm`, then `track --video`
// (the mono-visible cameras' detector, the adaptive radius): MOTA >= 0.90.
TEST(TrackVideo, SwarmPresetMotaAtLeast90Percent) { EXPECT_GE(SwarmMot().mota, 0.90); }

TEST(TrackVideo, SwarmPresetEveryFrameProcessedTracksOnTheUavs) {
  const std::string d = Dir("swarm");
  const Score s = ScorePreset("swarm", false);
  const auto& mot = s.mot;
  ASSERT_GT(mot.num_hypotheses, 0);
  // Issue 6's acceptance on the swarm from video. On the first 4 s: the
  // adaptive radius finds the faint drones the fixed R=20 misses (MOTA 0.18
  // -> 0.74), the per-camera miss-rate estimate and the track prior keep
  // two-view points (0.74 -> 0.84), the start-up bootstrap reports
  // first-frame drones from frame 2 (0.84 -> 0.873); on the whole 10 s
  // preset: 0.949, then 0.957 with the first frame's objects as the
  // temporal filter's first hits (frame 1), 0.968 with single-camera
  // bearing updates (uav4 over moving clouds, seen by one camera).
  EXPECT_GE(mot.mota, 0.95);
  EXPECT_GE(s.idm.idf1, 0.95);
  // Tracked positions closer to the truth than the localised points, on
  // the UAV-frames with both (measured 0.055 vs 0.068 m; over all tracked
  // frames 0.093 m, with the frames held by one camera's bearing, 0.3 m).
  ASSERT_GT(s.full.frames_with_both, 600);
  EXPECT_LT(s.full.tracked_rmse_with_point_m, s.full.point_rmse_with_track_m);
  // What is reported is real: few false tracks, close to the truth, no
  // identity switch.
  EXPECT_LE(mot.false_positives, mot.num_hypotheses / 10);
  EXPECT_LT(mot.rmse_m, 0.5);
  EXPECT_EQ(mot.id_switches, 0);

  // Every camera detected, points carry >= 2 views, the last frame set of
  // the videos went through.
  const auto gt = ReadGroundTruth(d + "/sim/gt.csv");
  const auto det = ReadObservations(d + "/det.csv");
  std::set<std::string> cameras;
  for (const auto& o : det) {
    cameras.insert(o.camera);
    EXPECT_TRUE(o.HasBox());
  }
  EXPECT_EQ(cameras.size(), 4u);
  const auto points = ReadPoints(d + "/points.csv");
  ASSERT_FALSE(points.empty());
  for (const auto& p : points) EXPECT_GE(p.n_views, 2);
  const auto tracks = ReadTracks(d + "/tracks.csv");
  ASSERT_FALSE(tracks.empty());
  EXPECT_LE(tracks.back().frame, gt.back().frame);
}

// Issue 6's acceptance from rendered video (MOTA and IDF1 >= 0.95): 0.956
// since the detector's start-up (first frame's objects as first hits, the
// tracklet's two-point velocity): 7 misses of 160, start-up only.
TEST(TrackVideo, CrossingPresetMotaAtLeast95Percent) {
  const Score s = Crossing();
  EXPECT_GE(s.mot.mota, 0.95);
  EXPECT_GE(s.idm.idf1, 0.95);
  EXPECT_LT(s.full.tracked_rmse_with_point_m, s.full.point_rmse_with_track_m);
  EXPECT_LT(s.mot.rmse_m, s.full.point_rmse_m);
}

TEST(TrackVideo, CrossingPresetBothUavsTrackedThroughTheCrossing) {
  const Score s = Crossing();
  ASSERT_GT(s.mot.num_hypotheses, 0);
  EXPECT_GE(s.idm.idf1, 0.95);
  // The bird and the static light make no track, no identity swaps at the
  // crossing.
  EXPECT_EQ(s.mot.false_positives, 0);
  EXPECT_EQ(s.mot.id_switches, 0);
  EXPECT_LT(s.mot.rmse_m, 0.2);
  std::set<std::string> cameras;
  for (const auto& o : ReadObservations(Dir("crossing") + "/det.csv")) cameras.insert(o.camera);
  EXPECT_EQ(cameras.size(), 3u);
}

// The per-camera detect stage classifies every candidate (the committed
// model): det.csv ends with class,class_score,tracklet, and the tracklet
// ids follow the UAVs (gt_2d.csv: a row within 6 px of exactly one UAV's
// true position is on it). Measured: uav1 keeps one tracklet a camera over
// all 80 frames; uav2's candidate merges with uav1's at the crossing
// (frames 44-46, uav1's tracklet) and comes out of it with a new id
// (frames 49-79), so a UAV has its tracklet before and after a crossing.
TEST(TrackVideo, CrossingPresetDetectionsCarryTheClassOfTheirTracklet) {
  const std::string d = Dir("crossing");
  std::ifstream det_file(d + "/det.csv");
  std::string header;
  std::getline(det_file, header);
  EXPECT_EQ(header, "frame,t,camera,x,y,w,h,score,class,class_score,tracklet");
  const auto det = ReadObservations(d + "/det.csv");
  ASSERT_FALSE(det.empty());
  for (const auto& o : det) {
    ASSERT_TRUE(o.HasClass());
    EXPECT_GE(o.class_score, 0.0);
    EXPECT_LE(o.class_score, 1.0);
    EXPECT_GE(o.tracklet, 0);
  }
  // The UAVs each row is on.
  std::vector<std::set<std::string>> on(det.size());
  std::map<std::pair<FrameIndex, std::string>, std::vector<std::size_t>> by_view;
  for (std::size_t i = 0; i < det.size(); ++i) by_view[{det[i].frame, det[i].camera}].push_back(i);
  std::ifstream gt_file(d + "/sim/gt_2d.csv");
  CsvReader gt(gt_file, d + "/sim/gt_2d.csv");
  gt.ReadHeader({"frame", "uav_id", "camera", "x", "y", "visible"});
  while (gt.Next()) {
    if (gt.Integer("visible") == 0) continue;
    const auto it = by_view.find({gt.Integer("frame"), gt.Text("camera")});
    if (it == by_view.end()) continue;
    for (const std::size_t i : it->second) {
      if (std::hypot(det[i].x - gt.Finite("x"), det[i].y - gt.Finite("y")) <= 6.0)
        on[i].insert(gt.Text("uav_id"));
    }
  }
  // (uav, camera) -> tracklet -> rows; (camera, tracklet) -> UAVs.
  std::map<std::pair<std::string, std::string>, std::map<int, int>> tracklets;
  std::map<std::pair<std::string, int>, std::set<std::string>> owners;
  for (std::size_t i = 0; i < det.size(); ++i) {
    if (on[i].size() != 1) continue;
    ++tracklets[{*on[i].begin(), det[i].camera}][det[i].tracklet];
    owners[{det[i].camera, det[i].tracklet}].insert(*on[i].begin());
  }
  EXPECT_EQ(tracklets.size(), 6u);  // two UAVs, three cameras
  for (const auto& [key, ids] : tracklets) {
    std::vector<int> counts;
    int total = 0;
    for (const auto& [id, n] : ids) {
      counts.push_back(n);
      total += n;
    }
    std::sort(counts.rbegin(), counts.rend());
    const int two = counts[0] + (counts.size() > 1 ? counts[1] : 0);
    std::cout << key.first << " in " << key.second << ": " << total << " rows, " << ids.size()
              << " tracklets, the largest " << counts[0] << ", the two largest " << two << "\n";
    EXPECT_GE(two, 0.95 * total) << key.first << " in " << key.second;
    if (key.first == "uav1") {
      EXPECT_GE(counts[0], 0.95 * total) << key.second;
    }
  }
  // A tracklet never jumps from one UAV to the other.
  for (const auto& [key, uavs] : owners)
    EXPECT_EQ(uavs.size(), 1u) << key.first << " tracklet " << key.second;
}

TEST(TrackVideo, BadInputExitsTwoWithOneLine) {
  const std::string d = Dir("swarm");
  const std::string out = testing::MakeTempDir("skywatch_track_video_bad");
  auto one_line = [](const testing::CommandResult& r) {
    return std::count(r.err.begin(), r.err.end(), '\n') == 1;
  };
  // A camera that is not in the rig.
  auto args =
      std::vector<std::string>{"track", "--rig", d + "/sim/rig.json", "--out", out + "/x.csv"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = args;
    a.insert(a.end(), extra.begin(), extra.end());
    return testing::RunSkywatch(a);
  };
  auto r =
      with({"--video", "nocam=" + d + "/sim/cam1.avi", "--video", "cam1=" + d + "/sim/cam1.avi"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'nocam' is not in"), std::string::npos) << r.err;
  EXPECT_TRUE(one_line(r)) << r.err;
  // A rig camera without a video.
  r = with({"--video", "cam1=" + d + "/sim/cam1.avi"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no video for camera 'cam2'"), std::string::npos) << r.err;
  // A missing file.
  auto videos = SwarmVideos();
  videos[1] = "cam1=" + out + "/missing.avi";
  r = with(videos);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.avi: no such video file"), std::string::npos) << r.err;
  EXPECT_TRUE(one_line(r)) << r.err;
  // A file that is not a video.
  std::ofstream(out + "/junk.avi") << "not a video\n";
  videos[1] = "cam1=" + out + "/junk.avi";
  r = with(videos);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("junk.avi"), std::string::npos) << r.err;
  EXPECT_TRUE(one_line(r)) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/x.csv"));
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace skywatch
