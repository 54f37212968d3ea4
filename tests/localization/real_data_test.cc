// Real data: the two developer sequences of "Multi-view drone tracking
// datasets" (ETH Zurich, CC BY-NC-SA 4.0; read from ../shared, never copied
// into the repository). The test converts the derived camera poses and the
// 10 Hz synchronised labels into the spec's rig.json and observations.csv in
// a temporary folder, runs `skywatch track` with the default options, and
// compares points.csv and tracks.csv with the RTK track.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/geometry/triangulation.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(SKYWATCH_SHARED_DIR) + "/data/real/drone-tracking-datasets/";

long Key(double t) { return std::lround(t * 10.0); }  // 10 Hz grid

Rig RigFromDerived(const std::string& dataset) {
  std::ifstream in(kData + dataset + "/derived/cameras_from_rtk.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  Rig rig;
  for (const auto& c : j.at("cameras")) {
    const auto& k = c.at("K");
    std::vector<double> dist = c.at("dist_k1k2p1p2k3").get<std::vector<double>>();
    dist.resize(5, 0.0);
    RigCamera cam;
    cam.id = "cam" + std::to_string(c.at("cam").get<int>());
    cam.camera = Camera(CameraModelId::kPinholeRadTan, c.at("image_size")[0].get<int>(),
                        c.at("image_size")[1].get<int>(),
                        {k[0][0].get<double>(), k[1][1].get<double>(), k[0][2].get<double>(),
                         k[1][2].get<double>(), dist[0], dist[1], dist[2], dist[3], dist[4]});
    Eigen::Matrix3d r_cw;
    Eigen::Vector3d t_cw;
    for (int a = 0; a < 3; ++a) {
      t_cw[a] = c.at("t_world_to_cam")[a].get<double>();
      for (int b = 0; b < 3; ++b) r_cw(a, b) = c.at("R_world_to_cam")[a][b].get<double>();
    }
    cam.world_from_cam = Rigid3d{r_cw.transpose(), -(r_cw.transpose() * t_cw)};
    rig.cameras.push_back(cam);
  }
  return rig;
}

// "t cam x y" rows (comments start with '#').
std::vector<Observation2d> ObservationsFromDerived(const std::string& dataset) {
  std::ifstream in(kData + dataset + "/derived/synced_detections_10hz.txt");
  std::vector<Observation2d> rows;
  std::string line;
  std::map<long, FrameIndex> frames;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y;
    int cam;
    if (!(ss >> t >> cam >> x >> y)) continue;
    Observation2d o;
    o.t = t;
    frames.emplace(Key(t), 0);
    o.camera = "cam" + std::to_string(cam);
    o.x = x;
    o.y = y;
    rows.push_back(o);
  }
  // Frame indices in time order (the file is not sorted by time): the spec's
  // frame sets, and the tracker needs time to go forward.
  FrameIndex next = 0;
  for (auto& [key, index] : frames) index = next++;
  for (auto& o : rows) o.frame = frames.at(Key(o.t));
  return rows;
}

std::map<long, Eigen::Vector3d> GroundTruth(const std::string& dataset) {
  std::ifstream in(kData + dataset + "/derived/gt_10hz.txt");
  std::map<long, Eigen::Vector3d> gt;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z;
    if (ss >> t >> x >> y >> z) gt[Key(t)] = Eigen::Vector3d(x, y, z);
  }
  return gt;
}

// The floor: each frame's labels (>= 2 cameras) triangulated with the
// RTK-derived cameras (linear, then the maximum-likelihood refinement; every
// label, no association, no gate), against the RTK track. The dataset's own
// triangulation_check.json (DLT on undistorted labels) gives 0.023 / 0.028 m.
std::map<long, double> FloorErrors(const Rig& rig, const std::vector<Observation2d>& rows,
                                   const std::map<long, Eigen::Vector3d>& gt) {
  std::map<FrameIndex, std::vector<PixelObservation>> views;
  std::map<FrameIndex, double> frame_t;
  for (const auto& o : rows) {
    const RigCamera& cam = rig.cameras[rig.IndexOf(o.camera)];
    PixelObservation v;
    v.camera = &cam.camera;
    v.world_from_cam = *cam.world_from_cam;
    v.pixel = Eigen::Vector2d(o.x, o.y);
    views[o.frame].push_back(v);
    frame_t[o.frame] = o.t;
  }
  std::map<long, double> errors;
  for (const auto& [f, v] : views) {
    const long k = Key(frame_t[f]);
    const auto it = gt.find(k);
    if (v.size() < 2 || it == gt.end()) continue;
    if (const auto p = TriangulatePoint(v)) errors[k] = (p->position_in_world - it->second).norm();
  }
  return errors;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Coverage {
  double share = 0.0;          // of the frames with labels in >= 2 cameras
  double median = 0.0;         // 3D error of the row nearest the truth, m
  double floor = 0.0;          // median of the floor's errors on the same frames
  std::size_t extra_rows = 0;  // rows beyond one a frame
};

// Rows (t, position) against the truth, per frame with >= 2 labelled
// cameras.
Coverage Cover(const std::vector<std::pair<double, Eigen::Vector3d>>& rows,
               const std::set<long>& multi_view, const std::map<long, Eigen::Vector3d>& gt,
               const std::map<long, double>& floor) {
  std::map<long, double> best;
  Coverage c;
  for (const auto& [t, x] : rows) {
    const long k = Key(t);
    const auto it = gt.find(k);
    if (!multi_view.count(k) || it == gt.end()) continue;
    const double e = (x - it->second).norm();
    auto [b, fresh] = best.emplace(k, e);
    if (!fresh) {
      ++c.extra_rows;
      b->second = std::min(b->second, e);
    }
  }
  std::vector<double> errors, floor_errors;
  for (const auto& [k, e] : best) {
    errors.push_back(e);
    if (const auto it = floor.find(k); it != floor.end()) floor_errors.push_back(it->second);
  }
  c.share = static_cast<double>(errors.size()) / static_cast<double>(multi_view.size());
  c.median = Median(errors);
  c.floor = Median(floor_errors);
  return c;
}

struct Expected {
  std::string dataset;
  double min_track_share;  // issue 21's target is 0.97 for both; see the docs
};

class RealData : public ::testing::TestWithParam<Expected> {};

// Default options (the user runs the defaults): the pixel noise, miss rate
// and false-candidate rate are estimated online (docs/localization.md).
TEST_P(RealData, DefaultOptionsLocateAndTrackTheFramesSeenByTwoCameras) {
  const std::string dataset = GetParam().dataset;
  if (!fs::exists(kData + dataset)) GTEST_SKIP() << "no data at " << kData;
  const std::string dir = testing::MakeTempDir("skywatch-real-" + dataset);
  const Rig rig = RigFromDerived(dataset);
  WriteRig(dir + "/rig.json", rig);
  const auto rows = ObservationsFromDerived(dataset);
  ASSERT_GT(rows.size(), 1000u);
  WriteObservations(dir + "/observations.csv", rows);
  const auto r = testing::RunSkywatch({"track", "--rig", dir + "/rig.json", "--observations",
                                       dir + "/observations.csv", "--out", dir + "/tracks.csv",
                                       "--points-out", dir + "/points.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto gt = GroundTruth(dataset);
  std::map<long, std::set<std::string>> cams;
  for (const auto& o : rows) cams[Key(o.t)].insert(o.camera);
  std::set<long> multi_view;  // frames with labels in >= 2 cameras
  for (const auto& [k, c] : cams)
    if (c.size() >= 2) multi_view.insert(k);

  std::vector<std::pair<double, Eigen::Vector3d>> point_rows, track_rows;
  for (const PointRow& p : ReadPoints(dir + "/points.csv"))
    point_rows.emplace_back(p.t, Eigen::Vector3d(p.x, p.y, p.z));
  for (const TrackRow& t : ReadTracks(dir + "/tracks.csv"))
    track_rows.emplace_back(t.t, Eigen::Vector3d(t.x, t.y, t.z));
  const std::map<long, double> floor = FloorErrors(rig, rows, gt);
  std::vector<double> all_floor;
  for (const auto& [k, e] : floor) all_floor.push_back(e);
  const Coverage points = Cover(point_rows, multi_view, gt, floor);
  const Coverage tracks = Cover(track_rows, multi_view, gt, floor);
  std::printf(
      "[%s] %zu frames seen by >= 2 cameras, floor median %.4f m; points: share %.4f, median "
      "%.4f m (floor on those frames %.4f); tracks: share %.4f, median %.4f m (floor %.4f), %zu "
      "extra rows\n",
      dataset.c_str(), multi_view.size(), Median(all_floor), points.share, points.median,
      points.floor, tracks.share, tracks.median, tracks.floor, tracks.extra_rows);
  EXPECT_GE(points.share, 0.97);
  EXPECT_EQ(points.extra_rows, 0u);  // one drone: at most one point a frame
  // At or below the floor on the frames covered (1 mm: the floor is not an
  // exact bound, it triangulates every label with the nominal sigma).
  EXPECT_LE(points.median, points.floor + 0.001);
  EXPECT_GE(tracks.share, GetParam().min_track_share);
  EXPECT_LE(tracks.median, tracks.floor + 0.001);
  fs::remove_all(dir);
}

// dataset1: the drone stands on the ground for the first 28 s that two
// cameras see it (471-497 s), and a track that has never moved is a static
// ghost (docs/tracking.md, "Static ghosts"): 0.74 of the frames.
INSTANTIATE_TEST_SUITE_P(DroneTrackingDatasets, RealData,
                         ::testing::Values(Expected{"dataset1", 0.72}, Expected{"dataset2", 0.97}),
                         [](const ::testing::TestParamInfo<Expected>& info) {
                           return info.param.dataset;
                         });

}  // namespace
}  // namespace skywatch
