// Real data: the two developer sequences of "Multi-view drone tracking
// datasets" (ETH Zurich, CC BY-NC-SA 4.0; read from ../shared, never copied
// into the repository). The test converts the derived camera poses and the
// 10 Hz synchronised labels into the spec's rig.json and observations.csv in
// a temporary folder, runs `skywatch track`, and compares points.csv with
// the RTK track.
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

class RealData : public ::testing::TestWithParam<std::string> {};

TEST_P(RealData, MedianErrorAgainstRtkIsBelowTenCentimetres) {
  const std::string dataset = GetParam();
  if (!fs::exists(kData + dataset)) GTEST_SKIP() << "no data at " << kData;
  const std::string dir = testing::MakeTempDir("skywatch-real-" + dataset);
  WriteRig(dir + "/rig.json", RigFromDerived(dataset));
  const auto rows = ObservationsFromDerived(dataset);
  ASSERT_GT(rows.size(), 1000u);
  WriteObservations(dir + "/observations.csv", rows);
  // Manual labels on consumer cameras: ~1 px noise, and labels often missing
  // in cameras that see the drone.
  const auto r = testing::RunSkywatch({"track", "--rig", dir + "/rig.json", "--observations",
                                       dir + "/observations.csv", "--out", dir + "/tracks.csv",
                                       "--points-out", dir + "/points.csv", "--pixel-sigma", "1.5",
                                       "--miss-probability", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto points = ReadPoints(dir + "/points.csv");
  const auto gt = GroundTruth(dataset);
  std::map<FrameIndex, double> frame_t;
  for (const auto& o : rows) frame_t[o.frame] = o.t;
  std::set<FrameIndex> multi_view_frames;  // frames with labels in >= 2 cameras
  std::map<FrameIndex, std::set<std::string>> cams;
  for (const auto& o : rows) cams[o.frame].insert(o.camera);
  for (const auto& [f, c] : cams)
    if (c.size() >= 2) multi_view_frames.insert(f);

  std::vector<double> errors;
  for (const PointRow& p : points) {
    const auto it = gt.find(Key(p.t));
    if (it == gt.end()) continue;
    errors.push_back((Eigen::Vector3d(p.x, p.y, p.z) - it->second).norm());
  }
  ASSERT_GT(errors.size(), 0.8 * multi_view_frames.size());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  std::printf("[%s] %zu points for %zu multi-view frames: median %.4f m, p90 %.4f m\n",
              dataset.c_str(), errors.size(), multi_view_frames.size(), median, p90);
  EXPECT_LE(median, 0.10);
  EXPECT_LE(points.size(), multi_view_frames.size());  // one drone: at most one point a frame
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(DroneTrackingDatasets, RealData,
                         ::testing::Values("dataset1", "dataset2"));

}  // namespace
}  // namespace skywatch
